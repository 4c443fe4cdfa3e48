// A view through perception and the affordance hierarchy in-process, without DDS: what the
// visualizer draws with --png.
#pragma once

#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/domain/primitive.hpp"
#include "afford/visualizer/render.hpp"

namespace afford::tools {

// Exactly one of `scene` (a built-in scene's first frame, with its camera pose) and `cloud_file`
// (an organized cloud file, with `camera_pose` X_WC x y z qx qy qz qw if given).
struct OfflineView {
  std::string scene, cloud_file;
  std::vector<double> camera_pose;
  std::string embodiment = "armar3";  // human, armar3, armar4 or a YAML file
};

struct OfflineAffordances {
  cloud::Cloud cloud;  // camera frame
  geometry::Pose3 X_WC;
  std::vector<domain::Primitive> primitives;             // world frame
  std::vector<visualizer::DrawnAffordance> affordances;  // world frame
};

// The view's primitives and the hierarchy's affordances of `labels` (empty: all) at or above
// `threshold`. Throws InvalidInput naming the scene, file or field at fault, or what perception
// rejected.
OfflineAffordances offline_affordances(const OfflineView& view, const std::vector<std::string>& labels,
                                       double threshold);

}  // namespace afford::tools
