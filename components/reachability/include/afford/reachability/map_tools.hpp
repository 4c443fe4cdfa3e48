// The stability-map tools of afford_reachability (build-map, info, query) as functions of the
// core, so the executable only parses options and a test or another tool can call them.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <string>

#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/stability_map.hpp"

namespace afford::reachability {

// The humanoid's end effectors' tool link and support by name, so `--end-effector left_hand` is
// enough for it; `tip` and `support`, when given, override them (other robots must give `tip`).
// Throws InvalidInput for an end effector without defaults and no `tip`.
void apply_end_effector_defaults(MapBuildParams& p, const std::string& tip, const std::string& support);

// What build_map_file is asked to do.
struct MapFileJob {
  std::string robot_path;  // URDF
  MapBuildParams params;
  std::string out_path;
  // An existing out_path of another robot, end effector, tool link or support is built again
  // instead of refused.
  bool replace_stale = false;
};

struct MapFileResult {
  StabilityMap map;
  bool interrupted = false;  // `stop` ended the build early; the saved map resumes it
  double seconds = 0.0;
};

// Builds the map of `job` (or resumes and refines an existing out_path up to params.samples),
// logging progress every 2 s, and writes it. `stop`, when set, ends the build after the current
// round; what was built is saved. Throws InvalidInput naming the file or parameter at fault.
MapFileResult build_map_file(const MapFileJob& job, const std::atomic<bool>* stop = nullptr);

// A map's header and coverage, as `afford_reachability info` prints it.
std::string map_info(const StabilityMap& map, const std::string& path);

// S_e(x, R) (eq. 9), manipulability, eq. 11 and the voxel's best of a pose in the base frame
// (x y z roll pitch yaw), as `afford_reachability query` prints it.
std::string query_map(const StabilityMap& map, const Eigen::Vector3d& position, const Eigen::Vector3d& rpy);

// "1m05s" or "42s".
std::string format_duration(double seconds);

}  // namespace afford::reachability
