#include "afford/reachability/reachability_messages.hpp"

#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::reachability {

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
