// The command-line options of a file source — depth image intrinsics and encoding, IMU file,
// camera pose — shared by afford_scene_source and afford_pipeline, so that one spelling reaches
// the same parameter in both.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "afford/common/command_line.hpp"
#include "afford/scene_source/source.hpp"

namespace afford::scene_source {

// What the options hold until parsing ends; apply_file_options moves it into the parameters.
struct FileOptions {
  std::string intrinsics_xml;
  std::vector<double> camera_pose;
  bool no_pose_estimate = false;
  std::optional<double> support_height;
};

void add_file_options(afford::cli::App& app, SceneSourceParams& params, FileOptions& options);
// After parsing: reads the intrinsics XML (throws InvalidInput naming it), sets the camera pose.
void apply_file_options(const FileOptions& options, SceneSourceParams& params);

}  // namespace afford::scene_source
