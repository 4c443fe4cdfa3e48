// Built-in synthetic scenes with exact ground truth, rendered through a structured-light
// depth-sensor model.
//
// Sensor model (Kinect v1 / Xtion class; whole-body paper II, "depth model"): depth comes from
// disparity d = f b / z [px]; the sensor resolves d in steps of 1/subpixel px, so depths fall on
// iso-disparity layers whose spacing grows as z^2 / (f b subpixel). With f = 580 px, b = 7.5 cm
// and 1/8 px steps, the layer range Gamma (eq. 2, twice the spacing) is 2.1 mm at 605 mm, the
// value of the paper's Fig. 3. Before quantization, Gaussian disparity noise (sigma in px) is
// added; pixels seen at grazing incidence and pixels beside depth edges (projector shadow) are
// dropped with probabilities that ramp up with the angle and the jump.
//
// Labels: label = 10 * object + part (object from 1; 0 = no measurement), as in mOSD where
// label / 10 is the object. Parts: box faces 0..5 (+x, -x, +y, -y, +z, -z of the box frame),
// cylinder side 0, top cap 1, bottom cap 2; sphere 0.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/scene_source/frame.hpp"

namespace afford::cloud {
struct Cloud;  // afford/common/point_cloud.hpp; kept out of this header to keep PCL out
}  // namespace afford::cloud

namespace afford::scene_source {

struct Shape {
  enum class Kind { Box, Cylinder, Sphere };
  Kind kind = Kind::Box;
  // Box: centre and axes; cylinder: centre, z = axis; sphere: centre (rotation unused).
  geometry::Pose3 X_WS;
  // Box: half extents; cylinder: (radius, radius, half length); sphere: (radius, -, -).
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  std::uint32_t object = 1;
  // Colour 0xRRGGBB.
  std::uint32_t color = 0xB0B0B0;
};

// A torus described exactly in the ground truth (the renderer approximates it with rods).
struct Torus {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double major_radius = 0.0;
  double minor_radius = 0.0;
};

struct SceneObject {
  std::uint32_t id = 1;  // object index in labels
  std::string name;
  // Affordance labels of the hierarchy paper's Table II expected on this object.
  std::vector<std::string> expected_affordances;
  std::optional<Torus> torus;
};

struct Scene {
  std::string name;
  std::vector<Shape> shapes;
  std::vector<SceneObject> objects;
  // The default camera: position and look-at target in the world frame (z up).
  Eigen::Vector3d camera_position = Eigen::Vector3d(-1.2, 0.0, 1.5);
  Eigen::Vector3d camera_target = Eigen::Vector3d(0.0, 0.0, 0.75);
};

// Names of the built-in scenes: table (default), staircase, ladder, valve, wall, clutter (the
// table with 18 objects, some touching, some stacked).
std::vector<std::string> scene_names();
// Throws InvalidInput for an unknown name, listing the known ones.
Scene make_scene(const std::string& name);

struct SensorModel {
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  Intrinsics intrinsics{580.0, 580.0, 319.5, 239.5};
  double baseline = 0.075;          // projector-camera baseline [m]
  double disparity_subpixel = 8.0;  // disparity steps per pixel
  double disparity_noise = 0.05;    // sigma of disparity noise [px]
  double min_depth = 0.5;           // [m], Kinect v1 near limit
  double max_depth = 8.0;           // [m]
  double grazing_start = 70.0;      // incidence angle where dropping starts [deg]
  double grazing_end = 85.0;        // incidence angle where every pixel is lost [deg]
  double edge_jump = 0.04;          // relative depth jump that marks an edge
  double edge_dropout = 0.6;        // probability to lose the far pixel beside an edge
  bool noise = true;                // false: exact depths (no quantization, noise or dropout)

  template <class Visitor>
  void visit(Visitor& v) {
    v("width", width, "image width [px]");
    v("height", height, "image height [px]");
    v("intrinsics", intrinsics, "pinhole intrinsics [px]");
    v("baseline", baseline, "projector-camera baseline [m]");
    v("disparity_subpixel", disparity_subpixel, "disparity steps per pixel (Kinect v1: 8)");
    v("disparity_noise", disparity_noise, "sigma of disparity noise [px]");
    v("min_depth", min_depth, "nearest measurable depth [m]");
    v("max_depth", max_depth, "farthest measurable depth [m]");
    v("grazing_start", grazing_start, "incidence angle where dropout starts [deg]");
    v("grazing_end", grazing_end, "incidence angle where every pixel is lost [deg]");
    v("edge_jump", edge_jump, "relative depth jump that marks an edge");
    v("edge_dropout", edge_dropout, "probability to lose the far pixel beside an edge");
    v("noise", noise, "false: exact depths");
  }
};

// The exact geometry seen by each pixel, independent of noise (rendered once per camera pose).
struct RayHits {
  std::uint32_t width = 0, height = 0;
  std::vector<float> depth;          // z in the camera frame [m]; 0 = nothing hit
  std::vector<float> cos_incidence;  // |cos| of the angle between ray and surface normal
  std::vector<std::uint32_t> label;  // 10 * object + part; 0 = nothing
  std::vector<std::uint32_t> color;  // 0xRRGGBB, shaded
};

RayHits render_exact(const Scene& scene, const geometry::Pose3& X_WC, const SensorModel& sensor);

// The sensor's view of `hits` for one frame: organized cloud (x y z rgb label) in the camera
// optical frame. `seed` and `frame_index` make the noise reproducible and different per frame.
cloud::CloudMessage simulate_sensor(const RayHits& hits, const SensorModel& sensor, std::uint64_t seed,
                                    std::uint64_t frame_index);
// The same into `out`, reusing its buffers and those of `scratch` (no allocation per frame once
// they have grown).
void simulate_sensor(const RayHits& hits, const SensorModel& sensor, std::uint64_t seed,
                     std::uint64_t frame_index, cloud::Cloud& scratch, cloud::CloudMessage& out);

// Depth after the iso-disparity quantization of `sensor` (no noise): the layer the sensor
// reports for true depth z.
double quantize_depth(double z, const SensorModel& sensor);

// Ground truth beside a rendered scene: camera, sensor, objects with their primitives (world
// frame; plane: n, d and polygon; cylinder: point, axis, radius, length; sphere: centre, radius)
// and expected affordances, and per-pixel labels run-length encoded per row.
nlohmann::json ground_truth(const Scene& scene, const geometry::Pose3& X_WC, const SensorModel& sensor,
                            const RayHits& hits);

}  // namespace afford::scene_source
