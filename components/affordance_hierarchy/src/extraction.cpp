#include "afford/affordance_hierarchy/extraction.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "afford/affordance_hierarchy/properties.hpp"
#include "afford/common/error.hpp"
#include "polygon.hpp"

namespace afford::affordance_hierarchy {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using perception::Primitive;

// Poses at t with grasp direction z and x axis x0 turned by k * angle_step about z.
void add_turns(std::uint32_t index, const Vector3d& t, const Vector3d& z, const Vector3d& x0, double angle_step,
               std::vector<PoseSample>& out) {
  const int turns = std::max(1, int(std::lround(2.0 * M_PI / angle_step)));
  const Vector3d zn = z.normalized();
  const Vector3d xn = (x0 - x0.dot(zn) * zn).normalized();
  for (int k = 0; k < turns; ++k) {
    const Vector3d x = Eigen::AngleAxisd(k * angle_step, zn) * xn;
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(2) = zn;
    R.col(1) = zn.cross(x);
    out.push_back({index, geometry::Pose3(R, t)});
  }
}

Vector3d any_perpendicular(const Vector3d& z) {
  const Vector3d a = std::abs(z.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  return z.cross(a).normalized();
}

}  // namespace

void sample_poses(const Primitive& p, std::uint32_t index, const ExtractionParams& params, std::vector<PoseSample>& out) {
  const double dx = params.step;
  require_input(dx > 0.0 && params.angle_step > 0.0, "affordance sampling: step and angle_step must be > 0");
  if (p.type == Primitive::Type::Plane) {
    if (p.boundary.size() < 3) return;
    const Eigen::Matrix3d R = p.pose.rotation_matrix();
    const Vector3d n = R.col(2);
    const std::vector<Vector2d> polygon = detail::plane_polygon(p);
    Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const auto& q : polygon) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    // The interior grid, offset by half a step so a square's samples sit symmetrically.
    for (double y = lo.y() + dx / 2; y < hi.y(); y += dx) {
      for (double x = lo.x() + dx / 2; x < hi.x(); x += dx) {
        if (!detail::inside(polygon, {x, y})) continue;
        add_turns(index, p.pose * Vector3d(x, y, 0), -n, R.col(0), params.angle_step, out);
      }
    }
    // Along the boundary, inset towards the inside of each edge (polygons are counter-clockwise
    // about n, so the inside is to the left of each edge).
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      const Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
      const double length = (b - a).norm();
      if (length < 1e-9) continue;
      const Vector2d tangent = (b - a) / length, left(-tangent.y(), tangent.x());
      for (double s = dx / 2; s < length; s += dx) {
        const Vector2d q = a + s * tangent + params.edge_inset * left;
        if (!detail::inside(polygon, q)) continue;
        add_turns(index, p.pose * Vector3d(q.x(), q.y(), 0), -n, R * Vector3d(tangent.x(), tangent.y(), 0),
                  params.angle_step, out);
      }
    }
  } else if (p.type == Primitive::Type::Cylinder && p.parameters.size() == 7) {
    const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
    const Vector3d a = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]).normalized();
    const double r = p.parameters[6], half = 0.5 * p.extents.z();
    const Vector3d u = any_perpendicular(a), w = a.cross(u);
    const int around = std::clamp(int(std::ceil(2 * M_PI * r / dx)), 4, 64);
    for (double t = -half + dx / 2; t < half; t += dx) {
      for (int k = 0; k < around; ++k) {
        const double phi = 2 * M_PI * k / around;
        const Vector3d radial = std::cos(phi) * u + std::sin(phi) * w;
        add_turns(index, c + t * a + r * radial, -radial, a, params.angle_step, out);
      }
    }
  } else if (p.type == Primitive::Type::Sphere && p.parameters.size() == 4) {
    const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
    const double r = p.parameters[3];
    const Vector3d up = p.up.norm() > 0 ? Vector3d(p.up.normalized()) : Vector3d::UnitZ();
    const Vector3d u = any_perpendicular(up), w = up.cross(u);
    const int rings = std::max(2, int(std::ceil(M_PI * r / dx)));
    for (int i = 1; i < rings; ++i) {
      const double theta = M_PI * i / rings;
      const int around = std::clamp(int(std::ceil(2 * M_PI * r * std::sin(theta) / dx)), 4, 64);
      for (int k = 0; k < around; ++k) {
        const double phi = 2 * M_PI * k / around;
        const Vector3d radial = std::cos(theta) * up + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * w);
        add_turns(index, c + r * radial, -radial, up.cross(radial).norm() > 1e-9 ? up.cross(radial) : u,
                  params.angle_step, out);
      }
    }
  }
}

Extractor::Extractor(const Hierarchy& hierarchy, const Embodiment& embodiment, const ExtractionParams& params)
    : hierarchy_(hierarchy), embodiment_(embodiment), params_(params) {
  validate(embodiment_);
  require_input(params_.step > 0.0, "affordance extraction: step must be > 0");
}

bool Extractor::bounded_by_bimanual_grasp(const std::string& label) const {
  if (label == "Bi-G-Pl" || label == "Bi-G-Pr") return true;
  const Definition& d = hierarchy_.definition(label);
  if (d.is_max) {
    return std::all_of(d.max_of.begin(), d.max_of.end(), [&](const std::string& m) { return bounded_by_bimanual_grasp(m); });
  }
  return std::any_of(d.product.begin(), d.product.end(), [&](const Term& t) {
    return t.kind == Term::Kind::Affordance && bounded_by_bimanual_grasp(t.name);
  });
}

void Extractor::extract(const std::vector<Primitive>& primitives, std::vector<Extracted>& out, ExtractionStats* stats,
                        const std::vector<std::string>& labels) const {
  out.clear();
  ExtractionStats local;
  const std::vector<std::string> wanted = labels.empty() ? hierarchy_.labels() : labels;
  std::vector<std::string> unimanual, bounded, unbounded;
  for (const auto& label : wanted) {
    const Definition& d = hierarchy_.definition(label);
    if (d.hands == 1) {
      unimanual.push_back(label);
    } else {
      (bounded_by_bimanual_grasp(label) ? bounded : unbounded).push_back(label);
    }
  }
  auto indices = [&](const std::vector<std::string>& names) {
    std::vector<std::size_t> out_indices;
    for (const auto& name : names) out_indices.push_back(hierarchy_.index_of(name));
    return out_indices;
  };
  const auto unimanual_index = indices(unimanual), bounded_index = indices(bounded), unbounded_index = indices(unbounded);
  Hierarchy::Memo memo;
  std::vector<double> per_sample;
  const double low = embodiment_.hand_length - 0.01, high = embodiment_.shoulder() + 0.01;
  std::vector<PoseSample> samples;
  std::vector<double> grasp;  // G(e) = max(G-Pl, G-Pr) per sample, for the pair bound
  for (std::uint32_t index = 0; index < primitives.size(); ++index) {
    const Primitive& p = primitives[index];
    samples.clear();
    sample_poses(p, index, params_, samples);
    local.samples += samples.size();
    grasp.assign(samples.size(), 1.0);
    // Every unimanual certainty of every sample once (the memo of the sample), reused by the pairs.
    const std::size_t n_defs = hierarchy_.size();
    const double unknown = std::numeric_limits<double>::quiet_NaN();
    per_sample.assign(samples.size() * n_defs, unknown);
    const bool need_grasp = !bounded.empty() && hierarchy_.contains("G");
    const std::size_t g_index = need_grasp ? hierarchy_.index_of("G") : 0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      memo.reset(n_defs);
      for (std::size_t u = 0; u < unimanual_index.size(); ++u) {
        const double c = hierarchy_.certainty(unimanual_index[u], p, samples[k].pose, nullptr, embodiment_, memo);
        if (c >= params_.threshold) out.push_back({unimanual[u], index, samples[k].pose, std::nullopt, c});
      }
      if (need_grasp) grasp[k] = hierarchy_.certainty(g_index, p, samples[k].pose, nullptr, embodiment_, memo);
      std::copy(memo.first.begin(), memo.first.end(), per_sample.begin() + std::ptrdiff_t(k * n_defs));
    }
    if (bounded.empty() && unbounded.empty()) continue;
    // Candidate pairs: within the distance window (for bounded labels), i < j.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::uint32_t i = 0; i < samples.size(); ++i) {
      for (std::uint32_t j = i + 1; j < samples.size(); ++j) {
        const double d = pair_distance(samples[i].pose, samples[j].pose);
        if (unbounded.empty() && (d < low || d > high)) continue;
        if (unbounded.empty() && grasp[i] * grasp[j] < params_.threshold) continue;
        pairs.emplace_back(i, j);
      }
    }
    local.pairs_in_window += pairs.size();
    const std::size_t stride = std::max<std::size_t>(1, (pairs.size() + params_.max_pairs - 1) / params_.max_pairs);
    for (std::size_t n = 0; n < pairs.size(); n += stride) {
      const auto [i, j] = pairs[n];
      ++local.pairs_evaluated;
      const double d = pair_distance(samples[i].pose, samples[j].pose);
      const bool in_bounds = d >= low && d <= high && grasp[i] * grasp[j] >= params_.threshold;
      memo.first.assign(per_sample.begin() + std::ptrdiff_t(i * n_defs), per_sample.begin() + std::ptrdiff_t((i + 1) * n_defs));
      memo.second.assign(per_sample.begin() + std::ptrdiff_t(j * n_defs), per_sample.begin() + std::ptrdiff_t((j + 1) * n_defs));
      memo.pair.assign(n_defs, unknown);
      auto evaluate = [&](const std::vector<std::string>& names, const std::vector<std::size_t>& indices) {
        for (std::size_t b = 0; b < names.size(); ++b) {
          const double c = hierarchy_.certainty(indices[b], p, samples[i].pose, &samples[j].pose, embodiment_, memo);
          if (c >= params_.threshold) out.push_back({names[b], index, samples[i].pose, samples[j].pose, c});
        }
      };
      if (in_bounds) evaluate(bounded, bounded_index);
      evaluate(unbounded, unbounded_index);
    }
    local.pairs_skipped_by_cap += pairs.size() - (pairs.size() + stride - 1) / stride;
  }
  if (stats != nullptr) *stats = local;
}

}  // namespace afford::affordance_hierarchy
