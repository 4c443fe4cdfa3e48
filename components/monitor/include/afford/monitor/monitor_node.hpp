// The monitor: a listener on afford's topics that says what arrives. Ports (all in):
//   /afford/camera/points  sensor_msgs/msg/PointCloud2    sensor_stream (decoded and validated as
//       a consumer would: a malformed cloud is counted invalid and named)
//   /afford/camera/imu     sensor_msgs/msg/Imu            sensor_stream
//   /afford/status         afford_msgs/msg/ComponentStatus status
//   /afford/primitives     afford_msgs/msg/PrimitiveArray state
//   /afford/patches        afford_msgs/msg/SurfacePatchArray state
//   /afford/occupancy      octomap_msgs/msg/Octomap       state
//   /afford/affordances    afford_msgs/msg/AffordanceArray state
//   /afford/hypotheses     afford_msgs/msg/HypothesisArray state
//   /afford/reachable      afford_msgs/msg/HypothesisArray state
// It publishes nothing (not even a heartbeat): watching a system does not change it.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "afford/dds/participant.hpp"

namespace afford::cloud {
struct Cloud;
}  // namespace afford::cloud

namespace afford::monitor {

// The topics --until names, as the monitor calls them.
inline const std::vector<std::string> kTopicNames = {"points",     "imu",       "primitives",
                                                     "patches",    "occupancy", "affordances",
                                                     "hypotheses", "reachable", "status"};

struct MonitorParams {
  bool quiet = false;        // print only the summary
  std::uint64_t clouds = 0;  // done once this many valid clouds came (0: not waited for)
  std::vector<std::pair<std::string, std::uint64_t>> until;  // done once each topic had this many
  double timeout = 0.0;   // [s] give up waiting for `clouds` / `until` (0: never)
  double duration = 0.0;  // [s] stop after this long (0: at shutdown, or when done)
};

// --until's TOPIC=N. Throws InvalidInput naming the argument when N is not a positive count or
// TOPIC is not one of kTopicNames.
std::pair<std::string, std::uint64_t> parse_until(const std::string& arg);

struct MonitorState;

class MonitorNode {
 public:
  MonitorNode(const MonitorParams& params, const dds::ParticipantOptions& participant);
  ~MonitorNode();
  // Listens until what the parameters wait for came (returns 0), the timeout passed (3), the
  // duration passed or a shutdown was requested (0).
  int run();
  // Counts, rates and the last message of each topic, as JSON.
  nlohmann::json summary() const;
  // One line of counts, for people.
  std::string summary_line() const;
  // The last valid cloud; false when none came.
  bool last_cloud(cloud::Cloud& out) const;

 private:
  std::unique_ptr<MonitorState> impl_;
};

}  // namespace afford::monitor
