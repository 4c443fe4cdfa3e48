#include "afford/reachability/reachability_messages.hpp"

#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::reachability {

Candidate from_msg(const afford_msgs::msg::Hypothesis& in) {
  Candidate c;
  c.id = in.id();
  const std::string what = "hypothesis " + std::to_string(in.id());
  require_input(!in.end_effector_poses().empty(), what + ": end_effector_poses is empty");
  for (std::size_t i = 0; i < in.end_effector_poses().size(); ++i) {
    c.end_effector_poses.push_back(
        dds::from_msg(in.end_effector_poses()[i], what + ": end_effector_poses[" + std::to_string(i) + "]"));
  }
  for (std::size_t k = 0; k < in.samples().size(); ++k) {
    const auto& sample = in.samples()[k];
    require_input(sample.end_effector_poses().size() == c.end_effector_poses.size(),
                  what + ": samples[" + std::to_string(k) + "] has " +
                      std::to_string(sample.end_effector_poses().size()) +
                      " end-effector poses, end_effector_poses " +
                      std::to_string(c.end_effector_poses.size()));
    c.samples.emplace_back();
    for (std::size_t i = 0; i < sample.end_effector_poses().size(); ++i) {
      c.samples.back().push_back(dds::from_msg(
          sample.end_effector_poses()[i],
          what + ": samples[" + std::to_string(k) + "].end_effector_poses[" + std::to_string(i) + "]"));
    }
  }
  c.primitive = in.primitive_ids().empty() ? 0u : in.primitive_ids()[0];
  double best = -1.0;
  for (const auto& belief : in.affordances()) {
    const double score = belief.existence() * belief.certainty();
    require_input(std::isfinite(score),
                  what + ": affordance '" + belief.label() + "' has a non-finite certainty");
    if (score > best) {
      best = score;
      c.label = belief.label();
    }
  }
  require_input(!c.label.empty(), what + ": affordances is empty");
  return c;
}

namespace {

void to_msg(const std::vector<EndEffectorScore>& scores,
            std::vector<afford_msgs::msg::EndEffectorStability>& out) {
  out.clear();
  for (const auto& s : scores) {
    afford_msgs::msg::EndEffectorStability m;
    m.end_effector(s.end_effector);
    m.stability(s.stability);
    m.manipulability(s.manipulability);
    m.reachable(s.reachable);
    out.push_back(m);
  }
}

}  // namespace

void annotate(const ScoredCandidate& scored, afford_msgs::msg::Hypothesis& out) {
  to_msg(scored.scores, out.stability());
  if (!scored.sample_scores.empty() && scored.sample_scores.size() == out.samples().size()) {
    for (std::size_t k = 0; k < out.samples().size(); ++k)
      to_msg(scored.sample_scores[k], out.samples()[k].stability());
    // The most stable sample first, its poses the hypothesis's.
    std::swap(out.samples()[0], out.samples()[scored.best_sample]);
    out.end_effector_poses(out.samples()[0].end_effector_poses());
  }
  out.hotspot(scored.hotspot);
  out.hotspot_score(scored.hotspot_score);
}

void to_marker(const std::vector<ProjectedVoxel>& voxels, double voxel_size, const std::string& end_effector,
               int id, const geometry::Pose3& X_WB, const std::string& frame_id,
               visualization_msgs::msg::Marker& out) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  out = visualization_msgs::msg::Marker();
  out.header().frame_id(frame_id);
  out.ns("stability/" + end_effector);
  out.id(id);
  out.type(M::CUBE_LIST);
  out.action(M::ADD);
  dds::to_msg(X_WB, out.pose());
  out.scale().x(0.8 * voxel_size);
  out.scale().y(0.8 * voxel_size);
  out.scale().z(0.8 * voxel_size);
  out.color().a(0.6f);
  double top = 0.0;
  for (const auto& v : voxels) top = std::max(top, v.value);
  for (const auto& v : voxels) {
    geometry_msgs::msg::Point p;
    p.x(v.center.x());
    p.y(v.center.y());
    p.z(v.center.z());
    out.points().push_back(p);
    // Blue (low) through green to red (high), like the PNG cuts.
    const double t = top > 0 ? v.value / top : 0.0;
    std_msgs::msg::ColorRGBA c;
    c.r(static_cast<float>(std::clamp(1.5 - std::abs(4.0 * t - 3.0), 0.0, 1.0)));
    c.g(static_cast<float>(std::clamp(1.5 - std::abs(4.0 * t - 2.0), 0.0, 1.0)));
    c.b(static_cast<float>(std::clamp(1.5 - std::abs(4.0 * t - 1.0), 0.0, 1.0)));
    c.a(0.6f);
    out.colors().push_back(c);
  }
}

}  // namespace afford::reachability
