#include "afford/affordance_hierarchy/rules.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {

using namespace decision;

namespace {

using domain::Primitive;
using Eigen::Vector3d;

// Parallel (or anti-parallel) within 10 degrees, as properties.hpp's extent allows for planes.
bool along(const Vector3d& a, const Vector3d& b) {
  return std::abs(a.normalized().dot(b.normalized())) > std::cos(10.0 * M_PI / 180.0);
}

std::uint32_t label_index(Extraction& out, const std::string& label) {
  for (std::uint32_t i = 0; i < out.labels.size(); ++i) {
    if (out.labels[i] == label) return i;
  }
  out.labels.push_back(label);
  return std::uint32_t(out.labels.size() - 1);
}

void start(Extraction& out) {
  out.labels.clear();
  out.poses.clear();
  out.affordances.clear();
  out.stats = {};
}

}  // namespace

void whole_body_rules(const std::vector<Primitive>& primitives, const WholeBodyRuleParams& rules,
                      const ExtractionParams& sampling, Extraction& out) {
  start(out);
  const std::uint32_t sp = label_index(out, "Sp"), ln = label_index(out, "Ln"), g = label_index(out, "G"),
                      hd = label_index(out, "Hd");
  const double eps = rules.orientation_epsilon;
  std::vector<PoseSample> samples;
  for (std::uint32_t index = 0; index < primitives.size(); ++index) {
    const Primitive& p = primitives[index];
    // (label, certainty, which turns: 0 any, 1 x along d, 2 y along d)
    struct Rule {
      std::uint32_t label;
      double certainty;
      int turns;
    };
    std::vector<Rule> fired;
    Vector3d d = p.pose.rotation_matrix().col(0);  // planes: the long in-plane axis
    if (p.type == Primitive::Type::Plane) {
      const double up = domain::up_angle(p);
      if (p.area >= rules.support_min_area) fired.push_back({sp, delta_r(0.0, eps, up), 0});
      if (p.area >= rules.lean_min_area) fired.push_back({ln, delta_r(M_PI / 2.0, eps, up), 0});
      if (p.area >= rules.grasp_min_area && p.area <= rules.grasp_max_area) fired.push_back({g, 1.0, 2});
    } else {
      double r = 0.0, length = 0.0;
      if (p.type == Primitive::Type::Cylinder && p.parameters.size() == 7) {
        r = p.parameters[6], length = p.extents.z();
        d = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]);
      } else if (p.type == Primitive::Type::Sphere && p.parameters.size() == 4) {
        r = p.parameters[3], length = 2.0 * r;
      } else {
        continue;
      }
      if (r >= rules.grasp_min_radius && r <= rules.grasp_max_radius && length <= rules.grasp_max_length) {
        fired.push_back({g, 1.0, p.type == Primitive::Type::Cylinder ? 1 : 0});
      }
      if (p.type == Primitive::Type::Cylinder && r >= rules.hold_min_radius && r <= rules.hold_max_radius &&
          length >= rules.hold_min_length) {
        fired.push_back({hd, 1.0, 1});
      }
    }
    bool any = false;
    for (const Rule& rule : fired) any = any || rule.certainty >= sampling.threshold;
    if (!any) continue;
    samples.clear();
    sample_poses(p, index, sampling, samples);
    out.stats.samples += samples.size();
    const auto first = std::uint32_t(out.poses.size());
    out.poses.insert(out.poses.end(), samples.begin(), samples.end());
    for (std::uint32_t k = 0; k < samples.size(); ++k) {
      const Eigen::Matrix3d R = samples[k].pose.rotation_matrix();
      for (const Rule& rule : fired) {
        if (rule.certainty < sampling.threshold) continue;
        if (rule.turns == 1 && !along(R.col(0), d)) continue;
        if (rule.turns == 2 && !along(R.col(1), d)) continue;
        out.affordances.push_back({rule.label, index, first + k, Extraction::kNone, rule.certainty});
      }
    }
  }
}

}  // namespace afford::affordance_hierarchy
