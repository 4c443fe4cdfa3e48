#include "afford/reachability/stability_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "afford/common/binary_file.hpp"
#include "afford/common/error.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::reachability {
namespace {

constexpr binary::Format kFormat{{'A', 'F', 'F', 'O', 'R', 'D', 'S', 'M'},
                                 MapHeader::kVersion,
                                 "an afford stability map",
                                 "rebuild it: afford_reachability build-map --replace-stale"};
constexpr double kPi = M_PI;

int bins(double range, double resolution) {
  return std::max(1, static_cast<int>(std::ceil(range / resolution - 1e-9)));
}

int clamp_bin(double value, double low, double width, int count) {
  const int i = static_cast<int>(std::floor((value - low) / width));
  return std::clamp(i, 0, count - 1);
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void require_compatible(const MapHeader& h, std::uint64_t robot_hash, const std::string& robot_name,
                        const std::string& end_effector, const std::string& path) {
  require_input(h.robot_hash == robot_hash, "map file '" + path + "' was built for robot '" + h.robot_name +
                                                "' (description hash " + std::to_string(h.robot_hash) +
                                                "), not for '" + robot_name + "' (hash " +
                                                std::to_string(robot_hash) + "); build a map for this robot");
  require_input(
      end_effector.empty() || h.end_effector == end_effector,
      "map file '" + path + "' is for end effector '" + h.end_effector + "', not '" + end_effector + "'");
}

Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Vector3d MapHeader::max() const {
  return min + position_resolution * Eigen::Vector3d(position_cells[0], position_cells[1], position_cells[2]);
}

std::size_t MapHeader::orientation_count() const {
  return static_cast<std::size_t>(orientation_cells[0]) * orientation_cells[1] * orientation_cells[2];
}

std::size_t MapHeader::cell_count() const {
  return static_cast<std::size_t>(position_cells[0]) * position_cells[1] * position_cells[2] *
         orientation_count();
}

StabilityMap::StabilityMap(MapHeader header) : header_(std::move(header)) {
  const MapHeader& h = header_;
  require_input(
      std::isfinite(h.position_resolution) && h.position_resolution >= 0.005 && h.position_resolution <= 1.0,
      "stability map: position_resolution must be in [0.005, 1] m, got " +
          std::to_string(h.position_resolution));
  require_input(std::isfinite(h.orientation_resolution) && h.orientation_resolution >= 0.05 &&
                    h.orientation_resolution <= kPi,
                "stability map: orientation_resolution must be in [0.05, pi] rad, got " +
                    std::to_string(h.orientation_resolution));
  require_input(h.min.allFinite(), "stability map: bounds must be finite");
  for (int i = 0; i < 3; ++i)
    require_input(h.position_cells[i] >= 1 && h.position_cells[i] <= 2000,
                  "stability map: position cells must be in [1, 2000] per axis");
  const std::array<int, 3> expected{bins(2 * kPi, h.orientation_resolution),
                                    bins(kPi, h.orientation_resolution),
                                    bins(2 * kPi, h.orientation_resolution)};
  if (h.orientation_cells == std::array<int, 3>{0, 0, 0}) header_.orientation_cells = expected;
  require_input(header_.orientation_cells == expected,
                "stability map: orientation cells do not match orientation_resolution " +
                    std::to_string(h.orientation_resolution));
  require_input(h.cell_count() <= (std::size_t{1} << 31), "stability map: " + std::to_string(h.cell_count()) +
                                                              " cells is too many (at most 2^31); "
                                                              "coarsen the resolution or tighten the bounds");
  require_input(std::isfinite(h.manipulability_scale) && h.manipulability_scale > 0.0,
                "stability map: manipulability_scale must be positive");
  stability_.assign(header_.cell_count(), 0);
  manipulability_.assign(header_.cell_count(), 0);
  voxel_best_.assign(header_.cell_count() / header_.orientation_count(), 0);
  inv_resolution_ = Eigen::Vector3d::Constant(1.0 / h.position_resolution);
  bin_width_ = {2 * kPi / header_.orientation_cells[0], kPi / header_.orientation_cells[1],
                2 * kPi / header_.orientation_cells[2]};
}

std::int64_t StabilityMap::position_cell_of(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d f = (p - header_.min).cwiseProduct(inv_resolution_);
  const auto& n = header_.position_cells;
  if (!(f.x() >= 0 && f.y() >= 0 && f.z() >= 0 && f.x() < n[0] && f.y() < n[1] && f.z() < n[2])) return -1;
  const std::int64_t voxel =
      (static_cast<std::int64_t>(f.x()) * n[1] + static_cast<std::int64_t>(f.y())) * n[2] +
      static_cast<std::int64_t>(f.z());
  return voxel * static_cast<std::int64_t>(header_.orientation_count());
}

std::int64_t StabilityMap::cell_of(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) const {
  const std::int64_t first = position_cell_of(p);
  if (first < 0) return -1;
  return orientation_cell(first, R);
}

std::int64_t StabilityMap::orientation_cell(std::int64_t first, const Eigen::Matrix3d& R) const {
  const Eigen::Vector3d rpy = roll_pitch_yaw(R);
  return orientation_cell_rpy(first, rpy[0], rpy[1], rpy[2]);
}

std::int64_t StabilityMap::orientation_cell_rpy(std::int64_t first, double roll, double pitch,
                                                double yaw) const {
  const auto wrap = [](double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); };
  const auto& n = header_.orientation_cells;
  const int ir = clamp_bin(wrap(roll), -kPi, bin_width_[0], n[0]);
  const int ip = clamp_bin(pitch, -kPi / 2, bin_width_[1], n[1]);
  const int iy = clamp_bin(wrap(yaw), -kPi, bin_width_[2], n[2]);
  return first + (static_cast<std::int64_t>(ir) * n[1] + ip) * n[2] + iy;
}

double StabilityMap::stability(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) const {
  const std::int64_t cell = cell_of(p, R);
  return cell < 0 ? 0.0 : dequantize(stability_[cell]);
}

double StabilityMap::manipulability(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) const {
  const std::int64_t cell = cell_of(p, R);
  return cell < 0 ? 0.0 : dequantize(manipulability_[cell]) * header_.manipulability_scale;
}

double StabilityMap::projected(const Eigen::Vector3d& p) const {
  const std::int64_t first = position_cell_of(p);
  if (first < 0) return 0.0;
  const std::size_t count = header_.orientation_count();
  unsigned sum = 0;
  for (std::size_t k = 0; k < count; ++k) sum += stability_[first + k];
  return sum / (255.0 * count);
}

bool StabilityMap::reachable(const Eigen::Vector3d& p) const { return voxel_best(p) > 0.0; }

double StabilityMap::voxel_best(const Eigen::Vector3d& p) const {
  const std::int64_t first = position_cell_of(p);
  if (first < 0) return 0.0;
  return dequantize(voxel_best_[first / static_cast<std::int64_t>(header_.orientation_count())]);
}

void StabilityMap::update_voxel_best() {
  const std::size_t count = header_.orientation_count();
  voxel_best_.assign(stability_.size() / count, 0);
  for (std::size_t v = 0; v < voxel_best_.size(); ++v)
    voxel_best_[v] = *std::max_element(stability_.begin() + v * count, stability_.begin() + (v + 1) * count);
}

std::pair<double, double> StabilityMap::reached_heights() const {
  const auto& n = header_.position_cells;
  int lowest = n[2], highest = -1;
  for (std::size_t v = 0; v < voxel_best_.size(); ++v) {
    if (voxel_best_[v] == 0) continue;
    const int iz = static_cast<int>(v % static_cast<std::size_t>(n[2]));  // voxels are x-major, z fastest
    lowest = std::min(lowest, iz);
    highest = std::max(highest, iz);
  }
  const double r = header_.position_resolution;
  return {header_.min.z() + lowest * r, header_.min.z() + (highest + 1) * r};
}

Eigen::Vector3d StabilityMap::voxel_center(int ix, int iy, int iz) const {
  return header_.min + header_.position_resolution * Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5);
}

Eigen::Matrix3d StabilityMap::bin_rotation(int ir, int ip, int iy) const {
  const double roll = -kPi + (ir + 0.5) * bin_width_[0];
  const double pitch = -kPi / 2 + (ip + 0.5) * bin_width_[1];
  const double yaw = -kPi + (iy + 0.5) * bin_width_[2];
  return rotation_from_rpy(roll, pitch, yaw);
}

void StabilityMap::merge_max(const std::vector<std::uint8_t>& stability,
                             const std::vector<std::uint8_t>& manipulability) {
  AFFORD_DEMAND(stability.size() == stability_.size() && manipulability.size() == manipulability_.size());
  for (std::size_t i = 0; i < stability_.size(); ++i) {
    stability_[i] = std::max(stability_[i], stability[i]);
    manipulability_[i] = std::max(manipulability_[i], manipulability[i]);
  }
  update_voxel_best();
}

void StabilityMap::set_counts(std::uint64_t samples, std::uint64_t valid_samples) {
  header_.samples = samples;
  header_.valid_samples = valid_samples;
}

std::size_t StabilityMap::filled_voxels() const {
  return static_cast<std::size_t>(
      std::count_if(voxel_best_.begin(), voxel_best_.end(), [](std::uint8_t v) { return v > 0; }));
}

std::size_t StabilityMap::filled_cells() const {
  return static_cast<std::size_t>(
      std::count_if(stability_.begin(), stability_.end(), [](std::uint8_t v) { return v > 0; }));
}

std::uint8_t StabilityMap::quantize(double value01) {
  // Reached cells keep at least 1 so a configuration on the polygon's edge still counts as reached.
  return static_cast<std::uint8_t>(std::clamp(static_cast<int>(std::lround(value01 * 255.0)), 1, 255));
}

void StabilityMap::save(const std::string& path) const {
  binary::Writer w;
  const MapHeader& h = header_;
  w.put_string(h.robot_name);
  w.put(h.robot_hash);
  w.put_string(h.end_effector);
  w.put_string(h.tip_link);
  w.put_string(h.support);
  w.put(h.position_resolution);
  w.put(h.orientation_resolution);
  for (int i = 0; i < 3; ++i) w.put(h.min[i]);
  for (int i = 0; i < 3; ++i) w.put(static_cast<std::int32_t>(h.position_cells[i]));
  for (int i = 0; i < 3; ++i) w.put(static_cast<std::int32_t>(h.orientation_cells[i]));
  w.put(h.seed);
  w.put(h.samples);
  w.put(h.valid_samples);
  w.put(h.manipulability_scale);
  w.put_bytes(stability_.data(), stability_.size());
  w.put_bytes(manipulability_.data(), manipulability_.size());
  binary::write_file(path, kFormat, w.bytes());
}

StabilityMap StabilityMap::load(const std::string& path) {
  const std::string bytes = binary::read_file(path, kFormat);
  binary::Reader r(bytes, path);
  MapHeader h;
  h.robot_name = r.string("robot_name");
  h.robot_hash = r.get<std::uint64_t>("robot_hash");
  h.end_effector = r.string("end_effector");
  h.tip_link = r.string("tip_link");
  h.support = r.string("support");
  h.position_resolution = r.number("position_resolution");
  h.orientation_resolution = r.number("orientation_resolution");
  for (int i = 0; i < 3; ++i) h.min[i] = r.number("min");
  for (int i = 0; i < 3; ++i) h.position_cells[i] = r.get<std::int32_t>("position_cells");
  for (int i = 0; i < 3; ++i) h.orientation_cells[i] = r.get<std::int32_t>("orientation_cells");
  h.seed = r.get<std::uint64_t>("seed");
  h.samples = r.get<std::uint64_t>("samples");
  h.valid_samples = r.get<std::uint64_t>("valid_samples");
  h.manipulability_scale = r.number("manipulability_scale");
  // The cells the header claims must be in the file before they are allocated: a corrupt header
  // claiming billions of cells made the constructor allocate them (found by fuzz_stability_map).
  {
    std::uint64_t claimed = 1;
    bool overflow = false;
    for (const auto n : {h.position_cells[0], h.position_cells[1], h.position_cells[2],
                         h.orientation_cells[0], h.orientation_cells[1], h.orientation_cells[2]}) {
      if (n <= 0) break;  // the constructor names the bad count
      overflow =
          overflow || claimed > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(n);
      if (!overflow) claimed *= static_cast<std::uint64_t>(n);
    }
    if (overflow || claimed > r.remaining() / 2) {
      r.fail(fmt::format("its header claims {} cells, but {} bytes follow it (truncated or corrupted)",
                         overflow ? std::string("more than 2^64") : std::to_string(claimed), r.remaining()));
    }
  }
  StabilityMap map = [&] {
    try {
      return StabilityMap(h);
    } catch (const InvalidInput& e) {
      r.fail(std::string("inconsistent header: ") + e.what());
    }
  }();
  const std::size_t cells = map.header_.cell_count();
  std::memcpy(map.stability_.data(), r.take(cells, "stability cells"), cells);
  std::memcpy(map.manipulability_.data(), r.take(cells, "manipulability cells"), cells);
  r.expect_end("the manipulability cells");
  map.update_voxel_best();
  return map;
}

}  // namespace afford::reachability
