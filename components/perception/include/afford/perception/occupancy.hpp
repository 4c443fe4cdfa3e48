// Occupied and free space (whole-body paper II, last stage): an OctoMap built by casting every
// depth ray from the camera's origin into the world frame. Cells along a ray become more likely
// free, the cell at its end more likely occupied (OctoMap's log-odds update), so the map learns
// empty space as well as surfaces, and accumulates over frames from a moving camera.
// Serialized the way octomap_msgs/Octomap carries a binary OcTree (id "OcTree", binary = true,
// data = OcTree::writeBinaryData), so ROS 2's octomap_msgs conversions read it unchanged.
// OctoMap stays behind this header (pimpl).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/common/point_cloud.hpp"

namespace afford::perception {

struct OccupancyParams {
  double resolution = 0.02;  // leaf size [m]
  double max_range = 4.0;    // rays are cut here [m]; farther Kinect depths are too coarse
  // Cast every stride-th pixel of every stride-th row: 80x60 rays of a VGA frame; 8 px span
  // 1.4 cm at 1 m and 2.8 cm at 2 m against 2 cm leaves, so near surfaces get no holes.
  int pixel_stride = 8;
  bool accumulate = true;  // false: every frame starts a new map

  template <class Visitor>
  void visit(Visitor& v) {
    v("resolution", resolution, "octree leaf size [m]");
    v("max_range", max_range, "ray length limit [m]");
    v("pixel_stride", pixel_stride, "cast every stride-th pixel and row");
    v("accumulate", accumulate, "accumulate frames (false: a new map per frame)");
  }
};

enum class Occupancy { Unknown, Free, Occupied };

class OccupancyMap {
 public:
  explicit OccupancyMap(const OccupancyParams& params = {});
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  // Casts the cloud's rays from the camera origin, the points mapped into the world by X_WC.
  // Returns the number of rays cast.
  std::size_t insert(const cloud::Cloud& cloud, const geometry::Pose3& X_WC);
  void clear();

  Occupancy query(const Eigen::Vector3d& p_W) const;
  std::size_t occupied_leaves() const;
  std::size_t free_leaves() const;
  double resolution() const;

  // octomap_msgs/Octomap's fields for this map.
  static const char* tree_type() { return "OcTree"; }
  std::vector<std::int8_t> serialize() const;
  // The inverse; throws InvalidInput naming what is wrong (type, resolution, truncated data).
  static OccupancyMap deserialize(const std::string& id, double resolution,
                                  const std::vector<std::int8_t>& data);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  OccupancyParams params_;
};

}  // namespace afford::perception
