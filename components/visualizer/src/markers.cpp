#include "afford/visualizer/markers.hpp"

#include <map>

#include "afford/dds/affordance_array.hpp"

namespace afford::visualizer {

using Eigen::Vector3d;

std::vector<DrawnAffordance> from_msg(const afford_msgs::msg::AffordanceArray& in) {
  std::vector<DrawnAffordance> out;
  out.reserve(in.affordances().size());
  const dds::AffordancePoses poses(in);
  for (const auto& a : in.affordances()) {
    const auto& X = poses.of(a);
    DrawnAffordance d;
    d.label = a.label();
    d.certainty = a.certainty();
    d.e1 = X[0];
    if (X.size() > 1) d.e2 = X[1];
    out.push_back(std::move(d));
  }
  return out;
}

void to_markers(const std::vector<DrawnAffordance>& affordances, const RenderParams& params,
                const std_msgs::msg::Header& header, visualization_msgs::msg::MarkerArray& out) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  out.markers().clear();
  visualization_msgs::msg::Marker clear;
  clear.header(header);
  clear.action(M::DELETEALL);
  out.markers().push_back(clear);
  std::map<std::string, std::size_t> marker_of;
  auto point = [](const Vector3d& v) {
    geometry_msgs::msg::Point p;
    p.x(v.x()), p.y(v.y()), p.z(v.z());
    return p;
  };
  for (const std::size_t i : drawing_order(affordances, params)) {
    const DrawnAffordance& a = affordances[i];
    auto it = marker_of.find(a.label);
    if (it == marker_of.end()) {
      visualization_msgs::msg::Marker m;
      m.header(header);
      m.ns(a.label);
      m.id(0);
      m.type(M::LINE_LIST);
      m.action(M::ADD);
      m.pose().orientation().w(1.0);
      m.scale().x(0.004);  // line width [m]
      m.color().a(1.0);
      it = marker_of.emplace(a.label, out.markers().size()).first;
      out.markers().push_back(m);
    }
    auto& m = out.markers()[it->second];
    double r, g, b;
    certainty_colour(a.certainty, r, g, b);
    std_msgs::msg::ColorRGBA c;
    c.r(float(r)), c.g(float(g)), c.b(float(b)), c.a(1.0f);
    auto segment = [&](const Vector3d& p0, const Vector3d& p1) {
      m.points().push_back(point(p0));
      m.points().push_back(point(p1));
      m.colors().push_back(c);
      m.colors().push_back(c);
    };
    for (const auto* e : {&a.e1, a.e2 ? &*a.e2 : nullptr}) {
      if (e == nullptr) continue;
      const auto [from, to] = pose_line(*e, params.line_length);
      segment(from, to);
    }
    if (a.e2) segment(a.e1.translation(), a.e2->translation());
  }
}

}  // namespace afford::visualizer
