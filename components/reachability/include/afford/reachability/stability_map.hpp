// A whole-body stability map S_e (whole-body paper III-B, eq. 8 with stability values): a 6D
// voxel grid over end-effector poses in the base frame B, each cell holding the best stability
// (eq. 9) of the sampled whole-body configurations that put end effector e in it, and beside it
// the best Yoshikawa manipulability among them.
//
// Cells: position in voxels of `position_resolution` (paper: 6 cm) from `min`; orientation as
// roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) in bins of about `orientation_resolution`
// (paper: 0.75 rad): roll and yaw over [-pi, pi), pitch over [-pi/2, pi/2]. Values are stored as
// bytes: 0 = no valid configuration reached the cell, k = 1..255 a best value of k/255 (for
// manipulability, of k/255 * manipulability_scale).
//
// The map is immutable once built or loaded, apart from the builder's merge (map_builder.hpp).
// B: on the ground between the feet of the reference stance, x forward, z up.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace afford::reachability {

struct MapHeader {
  static constexpr std::uint32_t kVersion = 2;  // 2: the common binary-file container
  std::string robot_name;
  std::uint64_t robot_hash = 0;                   // RobotModel::description_hash()
  std::string end_effector;                       // e.g. left_hand
  std::string tip_link;                           // the URDF link whose pose is mapped
  std::string support;                            // both_feet | left_foot | right_foot
  double position_resolution = 0.06;              // m
  double orientation_resolution = 0.75;           // rad (requested; bins divide the ranges evenly)
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // m, corner of cell (0, 0, 0)
  std::array<int, 3> position_cells{0, 0, 0};     // x, y, z
  std::array<int, 3> orientation_cells{0, 0, 0};  // roll, pitch, yaw
  std::uint64_t seed = 1;
  std::uint64_t samples = 0;        // configurations drawn so far (resume and refine go on from here)
  std::uint64_t valid_samples = 0;  // of those: within limits, collision-free, statically stable
  double manipulability_scale = 1.0;

  Eigen::Vector3d max() const;
  std::size_t cell_count() const;
  std::size_t orientation_count() const;
};

class StabilityMap {
 public:
  StabilityMap() = default;
  // An empty map: every cell unreached. Throws InvalidInput on bad resolutions or bounds.
  explicit StabilityMap(MapHeader header);

  const MapHeader& header() const { return header_; }

  // S_e(x, R) for an end-effector pose in B: 0 outside the bounds or when unreached.
  double stability(const Eigen::Vector3d& p_BE, const Eigen::Matrix3d& R_BE) const;
  double manipulability(const Eigen::Vector3d& p_BE, const Eigen::Matrix3d& R_BE) const;
  // Eq. 11: the mean of S_e(x, R) over every orientation bin at position x.
  double projected(const Eigen::Vector3d& p_BE) const;
  // Whether any orientation reaches the voxel of x.
  bool reachable(const Eigen::Vector3d& p_BE) const;
  // The best stability over all orientations of the voxel of x (0 when unreached or outside):
  // lets eq. 12's search skip voxels that cannot beat what it has.
  double voxel_best(const Eigen::Vector3d& p_BE) const;

  // Cell index of a pose, or -1 outside the bounds.
  std::int64_t cell_of(const Eigen::Vector3d& p_BE, const Eigen::Matrix3d& R_BE) const;
  std::int64_t position_cell_of(const Eigen::Vector3d& p_BE) const;  // first cell of the voxel
  // The cell of orientation R within the voxel whose first cell is `first`.
  std::int64_t orientation_cell(std::int64_t first, const Eigen::Matrix3d& R_BE) const;
  // The same from roll, pitch, yaw (roll and yaw any angle, wrapped; pitch in [-pi/2, pi/2]).
  std::int64_t orientation_cell_rpy(std::int64_t first, double roll, double pitch, double yaw) const;
  std::uint8_t raw_stability(std::int64_t cell) const { return stability_[cell]; }
  std::uint8_t raw_manipulability(std::int64_t cell) const { return manipulability_[cell]; }
  // Centre of a position voxel and rotation at the centre of an orientation bin.
  Eigen::Vector3d voxel_center(int ix, int iy, int iz) const;
  Eigen::Matrix3d bin_rotation(int iroll, int ipitch, int iyaw) const;

  // Raw cells, orientation fastest: ((((ix*ny + iy)*nz + iz)*nr + ir)*np + ip)*nyaw + iyaw.
  const std::vector<std::uint8_t>& stability_cells() const { return stability_; }
  const std::vector<std::uint8_t>& manipulability_cells() const { return manipulability_; }

  // Keeps the larger value per cell: how the builder merges thread-local grids and refinements.
  void merge_max(const std::vector<std::uint8_t>& stability, const std::vector<std::uint8_t>& manipulability);
  void set_counts(std::uint64_t samples, std::uint64_t valid_samples);

  // Coverage: position voxels with any orientation reached, and cells reached.
  std::size_t filled_voxels() const;
  std::size_t filled_cells() const;
  // The heights in B that any orientation reaches: [lowest, highest] voxel bounds [m]; an empty
  // map gives lowest > highest.
  std::pair<double, double> reached_heights() const;

  // Writes an afford binary file (afford/common/binary_file.hpp: magic "AFFORDSM", version,
  // checksum) whose payload is the header, the stability cells and the manipulability cells.
  // Throws InvalidInput when the file cannot be written.
  void save(const std::string& path) const;
  // Throws InvalidInput naming the file and what is wrong: not a map, another version, truncated,
  // corrupted (checksum), or inconsistent header fields.
  static StabilityMap load(const std::string& path);

  static std::uint8_t quantize(double value01);
  static double dequantize(std::uint8_t cell) { return cell / 255.0; }

 private:
  MapHeader header_;
  void update_voxel_best();
  std::vector<std::uint8_t> stability_, manipulability_;
  std::vector<std::uint8_t> voxel_best_;  // per position voxel: max over its orientation cells
  Eigen::Vector3d inv_resolution_ = Eigen::Vector3d::Zero();
  std::array<double, 3> bin_width_{0, 0, 0};
};

// Throws InvalidInput unless the map was built for this robot (description hash) and end
// effector; `path` names the file in the message.
void require_compatible(const MapHeader& header, std::uint64_t robot_hash, const std::string& robot_name,
                        const std::string& end_effector, const std::string& path);

// Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2].
Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& R);
// Its inverse: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

}  // namespace afford::reachability
