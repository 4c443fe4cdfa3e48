// The pictures a person reads without the terminal: a plan drawn with the robot doing it (its
// collision shapes at its stance, from forward kinematics; the arms along the trajectory as
// faded poses; the hands' paths; the chosen targets large and labelled), seen from the camera
// and from above; and a frame's affordances coloured by label. Each with a title and a legend.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afford/robot/robot_model.hpp"
#include "afford/visualizer/render.hpp"

namespace afford::visualizer {

// The robot as drawn: its model, where its root link stands, and configurations.
struct DrawnRobot {
  std::shared_ptr<const robot::RobotModel> model;
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  Eigen::VectorXd configuration;        // drawn solid: where the plan ends
  std::vector<Eigen::VectorXd> ghosts;  // drawn faded: along the trajectory
};

// A chosen pose, drawn large and labelled in both views.
struct DrawnTarget {
  std::string text;  // "left grasp"
  geometry::Pose3 pose;
  std::uint32_t color = 0x00B400;  // 0xRRGGBB
  bool ring = false;               // a ring (e.g. a pre-grasp), else a filled disc
};

struct PlanPicture {
  std::string title;  // e.g. "valve · Bi-Tn · SUCCESS"
  std::optional<DrawnRobot> robot;
  std::vector<DrawnTarget> targets;
  std::vector<DrawnPath> paths;
  std::vector<std::string> path_names;  // the legend's text of each path
};

// Where a picture's parts are, in PNG pixels, for whoever reads the picture back.
struct PictureLayout {
  int title_height = 0;
  int camera_x = 0, camera_y = 0;       // the camera view's top-left corner ...
  double camera_scale = 1.0;            // ... and PNG pixels per cloud pixel
  domain::CameraIntrinsics intrinsics;  // of the cloud, as fitted
  int overhead_x = 0, overhead_y = 0, overhead_width = 0, overhead_height = 0;  // 0 when absent
  double overhead_metres_per_pixel = 0.0;
  Eigen::Vector2d overhead_centre_W = Eigen::Vector2d::Zero();     // world x, y at the panel's centre
  std::size_t robot_pixels_camera = 0, robot_pixels_overhead = 0;  // pixels the solid robot covers
};

// The robot's colour in the plan picture (0xRRGGBB, shaded darker by the light's angle).
constexpr std::uint32_t kRobotColour = 0x9670D2;

// The camera's view of the organized cloud (X_WC its pose) beside an overhead view of the cloud,
// robot and targets. Throws InvalidInput when the cloud is not organized or the file cannot be
// written.
PictureLayout render_plan_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                              const PlanPicture& picture, const std::string& path);

struct AffordancePicture {
  std::string title;
  std::string top_label;                // drawn last, on top of the others (the task's label)
  std::vector<geometry::Pose3> ringed;  // poses ringed (the chosen targets)
  double min_certainty = 0.05;
  double line_length = 0.04;  // [m]
  double scale = 1.0;         // PNG pixels per cloud pixel
};

// Affordances over the cloud, one colour per label, brighter the more certain, with a legend of
// the labels drawn and their counts. Throws as render_plan_png.
PictureLayout render_affordances_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                                     const std::vector<DrawnAffordance>& affordances,
                                     const AffordancePicture& picture, const std::string& path);

// A label's colour (0xRRGGBB): distinct hues for the hierarchy's labels, fixed per label.
std::uint32_t label_colour(const std::string& label);

}  // namespace afford::visualizer
