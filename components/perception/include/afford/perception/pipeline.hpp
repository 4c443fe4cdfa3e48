// One perception frame, stage by stage (whole-body paper II; fusion paper III-A): planes,
// cylinders and spheres, their descriptions with shape scores, boundary and up-vector, surface
// normals and principal curvatures, supervoxel patches with their Local Curvature Frames —
// everything in the world frame through X_WC. The occupancy map (occupancy.hpp) is separate: it
// costs more than the rest and the node updates it on its own thread. The DDS node and afford_eval
// both run this; it has no DDS in it.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/common/tf_buffer.hpp"
#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/depth_model.hpp"
#include "afford/perception/occupancy.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/perception/primitives.hpp"
#include "afford/perception/surface_geometry.hpp"
#include "afford/perception/surface_patches.hpp"

namespace afford::perception {

struct PerceptionParams {
  DepthModelParams depth_model;
  PlaneSegmentationParams planes;
  CurvedPrimitiveParams curved;
  DescriptionParams description;
  SurfaceGeometryParams surface;
  SurfacePatchParams patches;
  OccupancyParams occupancy;
  bool find_curved = true;
  bool find_patches = true;
  PlateParams plates;
  bool find_plates = true;
  // Occupancy is updated every n-th frame (0: never); ray casting costs more than the rest.
  int occupancy_every = 5;
  // Up-vector in the world frame when there is no IMU; empty: the dominant support plane.
  std::vector<double> up;
  // X_WC as x y z qx qy qz qw when no pose arrives on /afford/camera/pose; empty: identity
  // (the world is the camera frame).
  std::vector<double> camera_pose;
  std::string world_frame = "world";
  // X_WC from /tf (world_frame <- the cloud's frame_id at the cloud's stamp), before
  // /afford/camera/pose and camera_pose.
  tf::TfParams tf;
  // Clouds with more points than this are rejected (a 1280x1024 sensor has 1.3 M).
  std::uint64_t max_points = 4000000;

  template <class Visitor>
  void visit(Visitor& v) {
    v("depth_model", depth_model, "structured-light depth model (whole-body paper eqs. 1-3)");
    v("planes", planes, "plane segmentation");
    v("curved", curved, "cylinders and spheres");
    v("description", description, "shape scores and boundaries");
    v("surface", surface, "normals and principal curvatures (eqs. 5-7, quadric fit)");
    v("patches", patches, "supervoxel surface patches (fusion paper III-A)");
    v("occupancy", occupancy, "OctoMap of occupied and free space");
    v("find_curved", find_curved, "look for cylinders and spheres");
    v("plates", plates, "plate-like assemblies of thin parts (a valve wheel) as planes");
    v("find_plates", find_plates, "look for plate-like assemblies among the points no primitive took");
    v("find_patches", find_patches, "compute surface patches");
    v("occupancy_every", occupancy_every, "update the occupancy map every n-th frame (0: never)");
    v("up", up, "up-vector x y z in the world frame when there is no IMU; empty = support plane");
    v("camera_pose", camera_pose, "X_WC x y z qx qy qz qw when none is published; empty = identity");
    v("world_frame", world_frame, "frame_id of the outputs when X_WC is known");
    v("tf", tf,
      "X_WC from /tf: world_frame <- the cloud's frame_id at its stamp, before /afford/camera/pose");
    v("max_points", max_points, "larger clouds are rejected");
  }
};

// Wall-clock time of each stage of one frame [ms].
struct StageTimes {
  double planes = 0, curved = 0, describe = 0, surface = 0, patches = 0, total = 0;
};

struct PerceptionFrame {
  std::vector<Primitive> primitives;        // world frame
  std::vector<SurfacePatchResult> patches;  // world frame
  UpSource up_source = UpSource::None;
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
  StageTimes times;
  // Why the frame gave nothing (empty cloud, no finite points, unorganized, ...); empty when
  // the frame was processed. A frame with structure but no primitive is not an error.
  std::string rejected;
  // How an unorganized cloud was organized as a depth image (cloud::organize); empty for an
  // organized one.
  std::string organized;
};

class PerceptionPipeline {
 public:
  explicit PerceptionPipeline(const PerceptionParams& params = {});

  // Processes one frame. Bad input gives an empty frame with `rejected` set, never a throw. An
  // unorganized cloud is first organized as the depth image of a camera at its origin looking
  // along +z (cloud::organize); one that cannot be (a 360-degree scan) is rejected.
  void process(const cloud::Cloud& cloud, const std::optional<Eigen::Vector3d>& accelerometer_C,
               const geometry::Pose3& X_WC, PerceptionFrame& out);

  // X_WC from params.camera_pose (identity when empty). Throws InvalidInput when malformed.
  geometry::Pose3 configured_camera_pose() const;
  const PerceptionParams& params() const { return params_; }
  // The intermediate results of the last frame (camera frame), for tests and tools.
  const PlaneSegmentation& planes() const { return planes_; }
  const SurfaceGeometry& surface() const { return surface_; }
  // The bytes held by the buffers reused across frames (their capacities), and their release:
  // after an outsized frame, so that its memory is not kept for good.
  std::size_t retained_bytes() const;
  void release_buffers();

  // Called as each stage of process() ends, with the stage's name ("planes", "surface",
  // "curved", "describe", "patches", "finalize"): profilers and the allocation test see the
  // stages apart.
  using StageObserver = void (*)(const char* stage, void* context);
  void set_stage_observer(StageObserver observer, void* context) {
    observer_ = observer;
    observer_context_ = context;
  }

 private:
  // `known_focal`: the camera's focal length when known (an organized unorganized cloud's), else 0.
  void process_organized(const cloud::Cloud& cloud, double known_focal,
                         const std::optional<Eigen::Vector3d>& accelerometer_C, const geometry::Pose3& X_WC,
                         PerceptionFrame& out);
  // process_organized()'s stages.
  void estimate_surface(const cloud::Cloud& cloud, double focal);
  void find_plates_in_rest(const cloud::Cloud& cloud);
  void fill_plane_samples(const cloud::Cloud& cloud, const std::vector<Primitive>& primitives, double focal);
  // The veil pixels that plates from planes_.planes[first] on took leave their veils.
  void release_plated_veil_pixels(std::size_t first);
  // Curved primitives that touch a plate from planes_.planes[first] on and lie flat on its plane
  // join it.
  void absorb_flat_curved(const cloud::Cloud& cloud, std::size_t first);
  void stage_done(const char* stage) const {
    if (observer_ != nullptr) observer_(stage, observer_context_);
  }
  PerceptionParams params_;
  DepthModel model_;
  PlaneSegmenter segmenter_;
  CurvedPrimitiveFinder curved_finder_;
  SurfaceEstimator surface_estimator_;
  SurfacePatcher patcher_;
  std::optional<Eigen::Vector3d> configured_up_;
  // Reused across frames.
  PlaneSegmentation planes_;
  std::vector<CurvedPrimitive> curved_;
  SurfaceGeometry surface_;
  std::vector<std::uint8_t> plane_mask_, taken_;
  PlateBuffers plate_buffers_;
  std::vector<bool> narrow_;  // per plane: narrow (a candidate part of a cylinder), once a frame
  std::vector<std::uint32_t> primitive_of_pixel_;
  cloud::Cloud organized_;  // an unorganized input, organized
  StageObserver observer_ = nullptr;
  void* observer_context_ = nullptr;
};

}  // namespace afford::perception
