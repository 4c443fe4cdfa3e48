#include "afford/reachability/map_tools.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::reachability {
namespace {

// Logs a build's progress at most every 2 s, and its end.
class ProgressLog {
 public:
  explicit ProgressLog(const std::string& end_effector)
      : end_effector_(end_effector), log_(log::get("reachability")) {}
  void operator()(const BuildProgress& p) {
    if (p.seconds - last_ < 2.0 && p.samples < p.target) return;
    last_ = p.seconds;
    const double rate = p.seconds > 0 ? p.samples / p.seconds : 0.0;
    const auto share = [&](std::uint64_t n) { return 100.0 * n / std::max<std::uint64_t>(1, p.samples); };
    log_->info(
        "{}: {:.0f}% {}/{} samples, {} valid ({:.0f}%; rejected: ik {:.0f}%, collision {:.0f}%, ground "
        "{:.0f}%, "
        "unstable {:.0f}%), {:.0f} samples/s, ETA {}",
        end_effector_, 100.0 * p.samples / std::max<std::uint64_t>(1, p.target), p.samples, p.target, p.valid,
        share(p.valid), share(p.ik_failed), share(p.self_collision), share(p.ground), share(p.unstable), rate,
        format_duration(rate > 0 ? (p.target - std::min(p.target, p.samples)) / rate : 0.0));
  }

 private:
  std::string end_effector_;
  std::shared_ptr<spdlog::logger> log_;
  double last_ = -10.0;
};

// Whether the existing file at `job.out_path` is resumed: it is, unless replace_stale is set and
// it maps another robot, end effector, tool link or support (or cannot be read).
bool resumable(const MapFileJob& job, const robot::RobotModel& model) {
  if (!std::filesystem::exists(job.out_path)) return false;
  if (!job.replace_stale) return true;
  try {
    const auto existing = StabilityMap::load(job.out_path);
    require_compatible(existing.header(), model.description_hash(), model.name(), job.params.end_effector,
                       job.out_path);
    require_input(
        existing.header().tip_link == job.params.tip_link && existing.header().support == job.params.support,
        fmt::format("map file '{}' maps link '{}' on {}, not '{}' on {}", job.out_path,
                    existing.header().tip_link, existing.header().support, job.params.tip_link,
                    job.params.support));
    return true;
  } catch (const InvalidInput& e) {
    log::get("reachability")->warn("{}; building it again", e.what());
    return false;
  }
}

}  // namespace

void apply_end_effector_defaults(MapBuildParams& p, const std::string& tip, const std::string& support) {
  struct Default {
    const char *name, *tip, *support;
  };
  static const Default defaults[] = {{"left_hand", "l_hand_tcp", "both_feet"},
                                     {"right_hand", "r_hand_tcp", "both_feet"},
                                     {"left_foot", "l_sole", "right_foot"},
                                     {"right_foot", "r_sole", "left_foot"}};
  bool known = false;
  for (const auto& d : defaults) {
    if (p.end_effector == d.name) {
      p.tip_link = d.tip;
      p.support = d.support;
      known = true;
    }
  }
  require_input(
      known || !tip.empty(),
      fmt::format("--end-effector '{}' has no default tool link (the humanoid's are left_hand, right_hand, "
                  "left_foot, right_foot); give --tip-link LINK and --support",
                  p.end_effector));
  if (!tip.empty()) p.tip_link = tip;
  if (!support.empty()) p.support = support;
}

MapFileResult build_map_file(const MapFileJob& job, const std::atomic<bool>* stop) {
  auto log = log::get("reachability");
  const MapBuildParams& params = job.params;
  const auto model = robot::RobotModel::from_urdf_file(job.robot_path);
  MapBuilder builder(model, params);
  ProgressLog progress(params.end_effector);
  const auto start = std::chrono::steady_clock::now();
  MapFileResult out;
  if (resumable(job, *model)) {
    out.map = StabilityMap::load(job.out_path);
    require_compatible(out.map.header(), model->description_hash(), model->name(), params.end_effector,
                       job.out_path);
    log->info("{}: resuming {} at {} samples, up to {}", params.end_effector, job.out_path,
              out.map.header().samples, params.samples);
    builder.extend(out.map, params.samples, std::ref(progress), stop);
  } else {
    const int threads = params.threads > 0 ? params.threads : int(std::thread::hardware_concurrency());
    log->info("{}: building {} (link {}, support {}) from {} with {} samples on {} threads, seed {}",
              params.end_effector, job.out_path, params.tip_link, params.support, job.robot_path,
              params.samples, threads, params.seed);
    out.map = builder.build(std::ref(progress), stop);
  }
  out.interrupted = stop != nullptr && stop->load();
  if (const auto dir = std::filesystem::path(job.out_path).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir);
  out.map.save(job.out_path);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  log->info("{}: wrote {} ({} samples, {} valid) in {}{}", params.end_effector, job.out_path,
            out.map.header().samples, out.map.header().valid_samples, format_duration(out.seconds),
            out.interrupted ? "; interrupted: run the same command again to resume" : "");
  return out;
}

std::string map_info(const StabilityMap& map, const std::string& path) {
  const MapHeader& h = map.header();
  const std::size_t voxels = map.stability_cells().size() / h.orientation_count();
  const double voxel_volume = std::pow(h.position_resolution, 3);
  std::string s = fmt::format("{}\n  robot {} (hash {:016x}), end effector {} (link {}), support {}\n", path,
                              h.robot_name, h.robot_hash, h.end_effector, h.tip_link, h.support);
  s += fmt::format(
      "  resolution {:.3f} m, {:.3f} rad; cells {} x {} x {} positions x {} x {} x {} orientations\n",
      h.position_resolution, h.orientation_resolution, h.position_cells[0], h.position_cells[1],
      h.position_cells[2], h.orientation_cells[0], h.orientation_cells[1], h.orientation_cells[2]);
  s += fmt::format("  bounds [{:.2f} {:.2f} {:.2f}] .. [{:.2f} {:.2f} {:.2f}] m\n", h.min.x(), h.min.y(),
                   h.min.z(), h.max().x(), h.max().y(), h.max().z());
  s += fmt::format("  samples {}, valid {} ({:.1f} %), seed {}\n", h.samples, h.valid_samples,
                   h.samples ? 100.0 * h.valid_samples / h.samples : 0.0, h.seed);
  s += fmt::format(
      "  coverage: {} of {} voxels reached ({:.3f} m^3 reachable volume), {} of {} cells ({:.2f} %)\n",
      map.filled_voxels(), voxels, map.filled_voxels() * voxel_volume, map.filled_cells(),
      map.stability_cells().size(), 100.0 * map.filled_cells() / map.stability_cells().size());
  return s;
}

std::string query_map(const StabilityMap& map, const Eigen::Vector3d& p, const Eigen::Vector3d& rpy) {
  const Eigen::Matrix3d R = rotation_from_rpy(rpy[0], rpy[1], rpy[2]);
  return fmt::format(
      "stability {:.4f}  manipulability {:.5f}  projected (eq. 11) {:.4f}  best in voxel {:.4f}\n",
      map.stability(p, R), map.manipulability(p, R), map.projected(p), map.voxel_best(p));
}

std::string format_duration(double seconds) {
  if (seconds >= 60)
    return fmt::format("{}m{:02d}s", static_cast<int>(seconds / 60), static_cast<int>(seconds) % 60);
  return fmt::format("{:.0f}s", seconds);
}

}  // namespace afford::reachability
