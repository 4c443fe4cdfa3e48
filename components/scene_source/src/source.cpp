#include "afford/scene_source/source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"

namespace afford::scene_source {
namespace fs = std::filesystem;

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
bool is_cloud_file(const fs::path& p) {
  const auto ext = lower(p.extension().string());
  return ext == ".pcd" || ext == ".ply";
}
bool is_image_file(const fs::path& p) {
  const auto ext = lower(p.extension().string());
  return ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".pgm";
}
Eigen::Vector3d to_vector(const std::vector<double>& v, const char* name) {
  if (v.size() != 3) {
    throw InvalidInput(std::string(name) + " needs 3 numbers [x, y, z], got " + std::to_string(v.size()));
  }
  return {v[0], v[1], v[2]};
}
}  // namespace

std::vector<std::string> list_directory_frames(const std::string& directory) {
  std::vector<fs::path> clouds, images;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    if (!entry.is_regular_file()) continue;
    if (is_cloud_file(entry.path())) clouds.push_back(entry.path());
    if (is_image_file(entry.path())) images.push_back(entry.path());
  }
  if (ec) throw InvalidInput(directory + ": cannot list directory: " + ec.message());
  std::vector<fs::path> chosen = clouds;
  if (chosen.empty()) {
    std::vector<fs::path> depth;
    for (const auto& p : images) {
      if (lower(p.filename().string()).find("depth") != std::string::npos) depth.push_back(p);
    }
    chosen = depth.empty() ? images : depth;
  }
  std::sort(chosen.begin(), chosen.end());
  std::vector<std::string> out;
  for (const auto& p : chosen) out.push_back(p.string());
  return out;
}

FrameSource::FrameSource(const SceneSourceParams& params)
    : params_(params), scratch_(std::make_unique<cloud::Cloud>()) {
  if (!(params.rate_hz > 0.0)) {
    throw InvalidInput("rate_hz = " + std::to_string(params.rate_hz) + " must be positive");
  }
  for (const auto& input : params.inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      const auto files = list_directory_frames(input);
      if (files.empty()) throw InvalidInput(input + ": directory holds no .pcd, .ply or depth images");
      items_.insert(items_.end(), files.begin(), files.end());
    } else if (fs::exists(input, ec)) {
      if (!is_cloud_file(input) && !is_image_file(input)) {
        throw InvalidInput(input + ": unsupported file type (expected .pcd .ply .png .tif .tiff .pgm)");
      }
      items_.push_back(input);
    } else {
      throw InvalidInput(input + ": no such file or directory");
    }
  }
  if (!params.imu_file.empty()) imu_acceleration_ = read_imu_acceleration(params.imu_file);
  validate(params.pose_estimation);
  if (!params.camera_pose.empty())
    configured_X_WC_ = geometry::pose_from_vector(params.camera_pose, "camera_pose");
  item_poses_.resize(items_.size());
  if (items_.empty()) {
    const Scene scene = make_scene(params.scene);
    const Eigen::Vector3d position = params.camera_position.empty()
                                         ? scene.camera_position
                                         : to_vector(params.camera_position, "camera_position");
    const Eigen::Vector3d target =
        params.camera_target.empty() ? scene.camera_target : to_vector(params.camera_target, "camera_target");
    X_WC_ = geometry::look_at(position, target, Eigen::Vector3d::UnitZ());
    hits_ = render_exact(scene, X_WC_, params.sensor);
    ground_truth_ =
        std::make_unique<nlohmann::json>(scene_source::ground_truth(scene, X_WC_, params.sensor, hits_));
    // The IMU at rest measures +g along world up, expressed in the camera frame.
    if (!imu_acceleration_) {
      imu_acceleration_ = X_WC_.rotation().conjugate() * Eigen::Vector3d(0.0, 0.0, 9.80665);
    }
    if (!params.ground_truth_file.empty()) {
      std::ofstream out(params.ground_truth_file);
      if (!out) throw InvalidInput(params.ground_truth_file + ": cannot open for writing");
      out << ground_truth_->dump(1) << "\n";
    }
  }
}

FrameSource::~FrameSource() = default;

const nlohmann::json& FrameSource::ground_truth() const {
  static const nlohmann::json empty = nlohmann::json::object();
  return ground_truth_ ? *ground_truth_ : empty;
}

bool FrameSource::has_frame(std::uint64_t index) const {
  if (params_.count != 0 && index >= params_.count) return false;
  if (params_.loop) return true;
  return index < (synthetic() ? 1 : items_.size());
}

Frame FrameSource::frame(std::uint64_t index) {
  Frame frame;
  this->frame(index, frame);
  return frame;
}

void FrameSource::frame(std::uint64_t index, Frame& frame) {
  frame.linear_acceleration_C = imu_acceleration_;
  if (synthetic()) {
    simulate_sensor(hits_, params_.sensor, params_.seed, index, *scratch_, frame.cloud);
    frame.origin = "synthetic:" + params_.scene;
  } else {
    const std::size_t item = index % items_.size();
    const std::string& path = items_[item];
    frame.origin = path;
    geometry::Pose3 viewpoint;
    frame.note.clear();
    if (is_cloud_file(path)) {
      frame.cloud = read_cloud_file(path, &viewpoint);
      // Unorganized (a PCD another tool wrote without its invalid points): organized again as a
      // depth image from the cloud's origin, so that the pose estimate and perception, which need
      // pixel neighbours, can run on it.
      if (frame.cloud.height <= 1 && frame.cloud.point_count() > 0) {
        const cloud::Cloud points = cloud::decode(frame.cloud);
        cloud::Cloud organized;
        const auto result = cloud::organize(points, organized);
        if (result.refused.empty()) frame.cloud = cloud::encode(organized);
        frame.note = result.describe();
      }
    } else {
      frame.cloud = read_depth_image(path, params_.intrinsics, params_.depth);
    }
    frame.first_read = !item_poses_[item];
    frame.warning.clear();
    if (frame.first_read) {
      item_poses_[item] = file_pose(frame.cloud, viewpoint);
      if (!is_cloud_file(path)) frame.warning = depth_image_warning(frame.cloud);
    }
    frame.X_WC = item_poses_[item]->X_WC;
    frame.pose_source = item_poses_[item]->source;
    frame.cloud.frame_id = params_.frame_id;
    return;
  }
  frame.X_WC = X_WC_;
  frame.pose_source = "the synthetic camera";
  frame.first_read = index == 0;
  frame.cloud.frame_id = params_.frame_id;
}

std::string FrameSource::depth_image_warning(const cloud::CloudMessage& cloud) const {
  std::string out;
  const Intrinsics defaults;
  const DepthEncoding default_depth;
  const auto& k = params_.intrinsics;
  if (k.fx == defaults.fx && k.fy == defaults.fy && k.cx == defaults.cx && k.cy == defaults.cy) {
    out +=
        "intrinsics are the defaults (fx fy 525, cx 319.5, cy 239.5: a Kinect v1 at 640x480); give --fx --fy "
        "--cx --cy "
        "(or --intrinsics-xml) for another camera";
  }
  if (params_.depth.kind == default_depth.kind && params_.depth.scale == default_depth.scale) {
    out += std::string(out.empty() ? "" : "; ") +
           "depth scale is the default 0.001 m per unit (millimetres); give "
           "--depth-scale (TUM: 0.0002) if the image stores another unit";
  }
  // Depth range: a structured-light or time-of-flight camera indoors sees 0.3-8 m.
  std::vector<float> z;
  const auto* fz = cloud.find_field("z");
  if (fz != nullptr && fz->datatype == std::uint8_t(cloud::Datatype::Float32)) {
    for (std::size_t i = 0; i < cloud.point_count(); i += 7) {
      float v;
      std::memcpy(&v, cloud.data.data() + i * cloud.point_step + fz->offset, sizeof v);
      if (std::isfinite(v)) z.push_back(v);
    }
  }
  const std::size_t decoded = (cloud.point_count() + 6) / 7;
  char text[240];
  if (z.empty()) {
    std::snprintf(text, sizeof(text),
                  "no pixel gives a depth within [%.2f, %.2f] m: check --depth-scale or --depth-encoding",
                  params_.depth.min_depth, params_.depth.max_depth);
    out += std::string(out.empty() ? "" : "; ") + text;
  } else {
    std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
    const double median = z[z.size() / 2];
    if (median > 8.0 || median < 0.25 || z.size() * 5 < decoded) {
      std::snprintf(
          text, sizeof(text),
          "median depth %.2f m over the %.0f %% of pixels within [%.2f, %.2f] m: a scale error is likely "
          "(check --depth-scale or --depth-encoding)",
          median, 100.0 * double(z.size()) / double(decoded), params_.depth.min_depth,
          params_.depth.max_depth);
      out += std::string(out.empty() ? "" : "; ") + text;
    }
  }
  return out;
}

FrameSource::ItemPose FrameSource::file_pose(const cloud::CloudMessage& cloud,
                                             const geometry::Pose3& viewpoint) const {
  if (configured_X_WC_) return {configured_X_WC_, "camera_pose (configured)"};
  // A VIEWPOINT with a position is a camera pose in a world (as write_pcd_file stores X_WC). One
  // with a rotation alone is PCL's sensor orientation, which its grabbers and viewers set by
  // their own conventions (0 0 0 0 1 0 0 on a cloud in the usual optical frame, y down): it says
  // nothing of where up is, and is ignored.
  if (viewpoint.translation().norm() > 1e-9) return {viewpoint, "the PCD's VIEWPOINT"};
  if (!params_.pose_estimation.enabled) return {std::nullopt, "none (no VIEWPOINT; estimation disabled)"};
  const auto estimate = estimate_camera_pose(cloud, imu_acceleration_, params_.pose_estimation);
  if (!estimate) {
    return {std::nullopt, std::string("none: no VIEWPOINT, and no plane facing ") +
                              (imu_acceleration_ ? "the IMU's up" : "the camera's up (-y)") +
                              " holds enough points to stand on"};
  }
  return {estimate->X_WC, "estimated: " + estimate->describe()};
}

}  // namespace afford::scene_source
