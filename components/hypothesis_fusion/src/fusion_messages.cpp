#include "afford/hypothesis_fusion/fusion_messages.hpp"

#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::hypothesis_fusion {

double to_seconds(const builtin_interfaces::msg::Time& stamp) {
  return double(stamp.sec()) + 1e-9 * double(stamp.nanosec());
}

void set_seconds(builtin_interfaces::msg::Time& stamp, double seconds) {
  const double whole = std::floor(seconds);
  std::uint32_t nanosec = std::uint32_t(std::llround((seconds - whole) * 1e9));
  std::int32_t sec = std::int32_t(whole);
  if (nanosec >= 1000000000u) nanosec -= 1000000000u, ++sec;
  stamp.sec(sec);
  stamp.nanosec(nanosec);
}

AffordanceSample from_msg(const afford_msgs::msg::Affordance& in, const dds::AffordancePoses& poses) {
  AffordanceSample s;
  require_input(!in.label().empty(), "affordance: label is empty");
  s.label = in.label();
  require_input(
      std::isfinite(in.certainty()) && in.certainty() >= 0.0 && in.certainty() <= 1.0,
      "affordance '" + s.label + "': certainty " + std::to_string(in.certainty()) + " is not in [0, 1]");
  s.certainty = in.certainty();
  s.source = in.source();
  s.X_FE = poses.of(in);
  s.primitive_ids.assign(in.primitive_ids().begin(), in.primitive_ids().end());
  s.action = in.action();
  return s;
}

void to_msg(const Hypothesis& in, afford_msgs::msg::Hypothesis& out) {
  out.id(in.id);
  dds::to_msg(in.X_WA(), out.pose().pose());
  const geometry::Matrix6d ros = geometry::covariance_to_ros(in.filter.covariance());
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) out.pose().covariance()[std::size_t(6 * r + c)] = ros(r, c);
  }
  out.end_effector_poses().resize(in.X_AE.size());
  for (std::size_t i = 0; i < in.X_AE.size(); ++i)
    dds::to_msg(in.X_WA() * in.X_AE[i], out.end_effector_poses()[i]);
  out.extent().x(in.extent.x());
  out.extent().y(in.extent.y());
  out.extent().z(in.extent.z());
  out.samples().clear();
  const auto add_sample = [&](const std::vector<geometry::Pose3>& X_AE, double certainty) {
    afford_msgs::msg::ActionSample m;
    m.end_effector_poses().resize(X_AE.size());
    for (std::size_t i = 0; i < X_AE.size(); ++i) dds::to_msg(in.X_WA() * X_AE[i], m.end_effector_poses()[i]);
    m.certainty(certainty);
    out.samples().push_back(std::move(m));
  };
  for (const auto& sample : in.samples) add_sample(sample.X_AE, sample.certainty);
  if (in.samples.empty()) {  // a single pose: the hypothesis itself
    double certainty = 0.0;
    for (const auto& b : in.beliefs) certainty = std::max(certainty, b.certainty);
    add_sample(in.X_AE, certainty);
  }
  out.primitive_ids().assign(in.primitive_ids.begin(),
                             in.primitive_ids.begin() + std::min<std::size_t>(2, in.primitive_ids.size()));
  out.affordances().resize(in.beliefs.size());
  for (std::size_t i = 0; i < in.beliefs.size(); ++i) {
    const AffordanceBelief& b = in.beliefs[i];
    auto& m = out.affordances()[i];
    m.label(b.label);
    m.certainty(b.certainty);
    m.existence(b.existence.probability());
    m.observation_count(b.observation_count);
  }
  set_seconds(out.first_seen(), in.first_seen);
  set_seconds(out.last_seen(), in.last_seen);
  out.stability().clear();
  out.hotspot(false);
  out.hotspot_score(0.0);
}

}  // namespace afford::hypothesis_fusion
