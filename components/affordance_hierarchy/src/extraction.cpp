#include "afford/affordance_hierarchy/extraction.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

#include "afford/affordance_hierarchy/properties.hpp"
#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"
#include "polygon.hpp"

namespace afford::affordance_hierarchy {

using namespace decision;

namespace {

using domain::Primitive;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Poses at t with grasp direction z and x axis x0 turned by k * angle_step about z.
void add_turns(std::uint32_t index, const Vector3d& t, const Vector3d& z, const Vector3d& x0,
               double angle_step, std::vector<PoseSample>& out) {
  const int turns = std::max(1, int(std::lround(2.0 * M_PI / angle_step)));
  const Vector3d zn = z.normalized();
  const Vector3d xn = (x0 - x0.dot(zn) * zn).normalized();
  for (int k = 0; k < turns; ++k) {
    const Vector3d x = Eigen::AngleAxisd(k * angle_step, zn) * xn;
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(2) = zn;
    R.col(1) = zn.cross(x);
    out.push_back({index, geometry::Pose3(R, t), 0.0});
  }
}

Vector3d any_perpendicular(const Vector3d& z) {
  const Vector3d a = std::abs(z.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  return z.cross(a).normalized();
}

// Where the samples of one primitive go: each pose's turns about z, when the region (if any)
// takes its position.
struct PoseSink {
  std::uint32_t index;
  const SampleRegion* region;
  double angle_step;
  std::vector<PoseSample>& out;
  void operator()(const Vector3d& t, const Vector3d& z, const Vector3d& x) const {
    if (region == nullptr || region->accepts(t)) add_turns(index, t, z, x, angle_step, out);
  }
};

// A plane's interior grid, offset by half a step so a square's samples sit symmetrically; then
// along the boundary every dx of arc length (over the whole boundary, so edges shorter than dx
// are not skipped), inset towards the inside of the edge (polygons are counter-clockwise about
// n, so the inside is to the left of each edge).
void sample_plane(const Primitive& p, double dx, double edge_inset, const PoseSink& add) {
  if (p.boundary.size() < 3) return;
  const Eigen::Matrix3d R = p.pose.rotation_matrix();
  const Vector3d n = R.col(2);
  const std::vector<Vector2d> polygon = detail::plane_polygon(p);
  const detail::EdgeSlabs along_x(polygon, nullptr, Vector2d::UnitX());
  Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& q : polygon) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  for (double y = lo.y() + dx / 2; y < hi.y(); y += dx) {
    for (double x = lo.x() + dx / 2; x < hi.x(); x += dx) {
      if (detail::inside(polygon, along_x, {x, y})) add(p.pose * Vector3d(x, y, 0), -n, R.col(0));
    }
  }
  double next = dx / 2;  // arc length of the next sample
  double walked = 0.0;   // arc length at the start of the current edge
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const double length = (b - a).norm();
    if (length < 1e-9) continue;
    const Vector2d tangent = (b - a) / length, left(-tangent.y(), tangent.x());
    for (; next < walked + length; next += dx) {
      const Vector2d q = a + (next - walked) * tangent + edge_inset * left;
      if (!detail::inside(polygon, along_x, q)) continue;
      add(p.pose * Vector3d(q.x(), q.y(), 0), -n, R * Vector3d(tangent.x(), tangent.y(), 0));
    }
    walked += length;
  }
}

// Cross-sections every dx, symmetric about the middle and through it: the middle is where the
// chord along the axis is longest (eq. 2), the one place a hand as broad as a short can fits
// along it.
void sample_cylinder(const Primitive& p, double dx, const PoseSink& add) {
  const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
  const Vector3d a = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]).normalized();
  const double r = p.parameters[6], half = 0.5 * p.extents.z();
  const Vector3d u = any_perpendicular(a), w = a.cross(u);
  const int around = std::clamp(int(std::ceil(2 * M_PI * r / dx)), 4, 64);
  const int sections = std::max(0, int(std::ceil(half / dx - 1e-9)) - 1);
  for (int j = -sections; j <= sections; ++j) {
    const double t = j * dx;
    for (int k = 0; k < around; ++k) {
      const double phi = 2 * M_PI * k / around;
      const Vector3d radial = std::cos(phi) * u + std::sin(phi) * w;
      add(c + t * a + r * radial, -radial, a);
    }
  }
}

// The half of the tube facing along the axis, the side perception saw (the axis points towards
// the camera): from the ring's outer edge over its front to its inner edge. The far side faces
// what the ring is mounted on (a valve's wall, a steering column).
void sample_torus(const Primitive& p, double dx, const PoseSink& add) {
  const Vector3d c(p.parameters[0], p.parameters[1], p.parameters[2]);
  const Vector3d a = Vector3d(p.parameters[3], p.parameters[4], p.parameters[5]).normalized();
  const double R = p.parameters[6], r = p.parameters[7];
  const Vector3d u = any_perpendicular(a), w = a.cross(u);
  const int along = std::clamp(int(std::ceil(2 * M_PI * R / dx)), 8, 256);
  const int around = std::clamp(int(std::ceil(M_PI * r / dx)) + 1, 3, 33);
  for (int i = 0; i < along; ++i) {
    const double phi = 2 * M_PI * i / along;
    const Vector3d out_of_ring = std::cos(phi) * u + std::sin(phi) * w, tangent = a.cross(out_of_ring);
    for (int k = 0; k < around; ++k) {
      const double theta = M_PI * k / (around - 1);
      const Vector3d radial = std::cos(theta) * out_of_ring + std::sin(theta) * a;
      add(c + R * out_of_ring + r * radial, -radial, tangent);
    }
  }
}

// Rings of latitude about the primitive's up, every dx of arc, poles left out.
void sample_sphere(const Primitive& p, double dx, const PoseSink& add) {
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
      const Vector3d radial =
          std::cos(theta) * up + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * w);
      add(c + r * radial, -radial, up.cross(radial).norm() > 1e-9 ? up.cross(radial) : u);
    }
  }
}

}  // namespace

void sample_poses(const Primitive& p, std::uint32_t index, const ExtractionParams& params,
                  std::vector<PoseSample>& out, const SampleRegion* region) {
  const double dx = params.step;
  require_input(dx > 0.0 && params.angle_step > 0.0, "affordance sampling: step and angle_step must be > 0");
  const std::size_t first = out.size();
  const PoseSink add{index, region, params.angle_step, out};
  if (p.type == Primitive::Type::Plane) {
    sample_plane(p, dx, params.edge_inset, add);
  } else if (p.type == Primitive::Type::Cylinder && p.parameters.size() == 7) {
    sample_cylinder(p, dx, add);
  } else if (p.type == Primitive::Type::Torus && p.parameters.size() == 8) {
    sample_torus(p, dx, add);
  } else if (p.type == Primitive::Type::Sphere && p.parameters.size() == 4) {
    sample_sphere(p, dx, add);
  }
  // Every pose added is stamped with the step it was sampled at.
  for (std::size_t k = first; k < out.size(); ++k) out[k].step = dx;
}

Extractor::Extractor(const Hierarchy& hierarchy, const Embodiment& embodiment, const ExtractionParams& params)
    : hierarchy_(hierarchy), embodiment_(embodiment), params_(params), compiled_(hierarchy, embodiment) {
  require_input(params_.step > 0.0 && params_.pair_step > 0.0,
                "affordance extraction: step and pair_step must be > 0");
  require_input(std::isfinite(params_.action_radius) && params_.action_radius >= 0.0 &&
                    std::isfinite(params_.far_step) && params_.far_step >= 0.0,
                "affordance extraction: action_radius and far_step must be finite and >= 0");
}

bool Extractor::bounded_by_bimanual_grasp(const std::string& label) const {
  if (label == "Bi-G-Pl" || label == "Bi-G-Pr") {
    // Only in Table II's form: each G-Pl (G-Pr) and the window [hand_length, shoulder].
    const Definition& d = hierarchy_.definition(label);
    auto has = [&](Term::Kind kind, const std::string& name, Term::Function f, const std::string& beta) {
      return std::any_of(d.product.begin(), d.product.end(), [&](const Term& t) {
        return t.kind == kind && t.name == name &&
               (kind != Term::Kind::Decision || (t.function == f && t.beta == beta));
      });
    };
    const std::string grasp = label == "Bi-G-Pl" ? "G-Pl" : "G-Pr";
    return !d.is_max && has(Term::Kind::Each, grasp, Term::Function::GammaT, "") &&
           has(Term::Kind::Decision, "pair_distance", Term::Function::GammaT, "hand_length") &&
           has(Term::Kind::Decision, "pair_distance", Term::Function::NotGammaT, "shoulder");
  }
  const Definition& d = hierarchy_.definition(label);
  if (d.is_max) {
    return std::all_of(d.max_of.begin(), d.max_of.end(),
                       [&](const std::string& m) { return bounded_by_bimanual_grasp(m); });
  }
  return std::any_of(d.product.begin(), d.product.end(), [&](const Term& t) {
    return t.kind == Term::Kind::Affordance && bounded_by_bimanual_grasp(t.name);
  });
}

namespace {

// Pairs (i < j) of points whose distance lies in [low, high], found through a uniform grid of
// cells `high` wide: each point meets only the points of its own and the 26 neighbouring cells.
template <class Accept>
void pairs_in_window(const std::vector<Vector3d>& points, const std::vector<std::uint32_t>& candidates,
                     double low, double high, Accept&& accept,
                     std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) {
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  auto cell_of = [&](const Vector3d& t) {
    return Eigen::Vector3i(int(std::floor(t.x() / high)), int(std::floor(t.y() / high)),
                           int(std::floor(t.z() / high)));
  };
  auto key = [](const Eigen::Vector3i& c) {
    return (std::uint64_t(std::uint32_t(c.x()) & 0x1FFFFF) << 42) |
           (std::uint64_t(std::uint32_t(c.y()) & 0x1FFFFF) << 21) |
           std::uint64_t(std::uint32_t(c.z()) & 0x1FFFFF);
  };
  for (const std::uint32_t i : candidates) cells[key(cell_of(points[i]))].push_back(i);
  const double low2 = low * low, high2 = high * high;
  for (const std::uint32_t i : candidates) {
    const Eigen::Vector3i c = cell_of(points[i]);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = cells.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end()) continue;
          for (const std::uint32_t j : it->second) {
            if (j <= i) continue;
            const double d2 = (points[i] - points[j]).squaredNorm();
            if (d2 >= low2 && d2 <= high2 && accept(i, j)) out.emplace_back(i, j);
          }
        }
      }
    }
  }
  // The order is the candidates' and the cells' (fixed), not the hash map's.
}

}  // namespace

// One extract() call: the labels asked for by kind (unimanual, bimanual bounded by the pair
// grasp, other bimanual), the pair window, the sampling regions, and the scratch reused over the
// primitives.
struct Extractor::Pass {
  Pass(const Extractor& x, const std::vector<std::string>& labels, const Eigen::Vector2d& action_centre,
       const Eigen::AlignedBox3d* focus)
      : x(x),
        n(x.compiled_.size()),
        threshold(x.params_.threshold),
        cropped(x.params_.action_radius > 0.0),
        near{action_centre, x.params_.action_radius, true, focus},
        far{action_centre, x.params_.action_radius, false, focus},
        pair_values(n) {
    for (const auto& label : labels.empty() ? x.hierarchy_.labels() : labels) {
      const std::size_t index = x.hierarchy_.index_of(label);
      if (x.hierarchy_.definition(label).hands == 1) {
        unimanual_labels.push_back(index);
      } else {
        (x.bounded_by_bimanual_grasp(label) ? bounded : unbounded).push_back(index);
      }
    }
    // G(e) = max(G-Pl, G-Pr), the pair bound of the bounded labels (Table II defines both).
    pl = bounded.empty() ? 0 : x.hierarchy_.index_of("G-Pl");
    pr = bounded.empty() ? 0 : x.hierarchy_.index_of("G-Pr");
    // The window's margin: beyond it the distance sigmoid (lambda_t, eq. 5) is below the
    // threshold, sigm < t  <=>  lambda_t |d - beta| > ln(1/t - 1); plus 1 mm. A threshold <= 0
    // reports every certainty: then every pair is evaluated.
    const double margin = threshold > 0.0 ? std::max(0.0, std::log(1.0 / threshold - 1.0)) / kLambdaT + 0.001
                                          : std::numeric_limits<double>::infinity();
    if (!std::isfinite(margin)) {
      unbounded.insert(unbounded.end(), bounded.begin(), bounded.end());
      bounded.clear();
    }
    low = x.embodiment_.hand_length - margin;
    high = x.embodiment_.shoulder() + margin;
    pair_params = x.params_;
    pair_params.step = x.params_.pair_step;
    // Where the robot can act (action_radius) and the task's region (`focus`): full resolution
    // and pairs inside, far_step beyond.
    far_params = x.params_;
    far_params.step = x.params_.far_step;
  }

  void primitive(const Primitive& p, std::uint32_t index, Extraction& out) {
    const ShapeQuery shape(p);
    const CompiledHierarchy::Bound bound = x.compiled_.bind(p);
    unimanual(p, index, shape, bound, out);
    if (!bounded.empty() || !unbounded.empty()) bimanual(p, index, shape, bound, out);
  }

 private:
  void evaluate_unimanual(const CompiledHierarchy::Bound& bound, const ShapeQuery& shape,
                          const std::vector<PoseSample>& poses, std::vector<double>& into,
                          std::vector<CompiledHierarchy::Hand>* hands_out) const {
    into.assign(poses.size() * n, 0.0);
    if (hands_out != nullptr) hands_out->resize(poses.size());
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const Eigen::Matrix3d R = poses[k].pose.rotation_matrix();
      const Vector3d& t = poses[k].pose.translation();
      x.compiled_.unimanual(bound, shape.extents_at(t, R), threshold, &into[k * n]);
      if (hands_out != nullptr) (*hands_out)[k] = {t, R.col(0)};
    }
  }

  // The primitive's pose samples (full resolution where the robot acts, far_step beyond) and the
  // unimanual labels at or above the threshold on each.
  void unimanual(const Primitive& p, std::uint32_t index, const ShapeQuery& shape,
                 const CompiledHierarchy::Bound& bound, Extraction& out) {
    samples.clear();
    sample_poses(p, index, x.params_, samples, cropped ? &near : nullptr);
    if (cropped && x.params_.far_step > 0.0) sample_poses(p, index, far_params, samples, &far);
    out.stats.samples += samples.size();
    evaluate_unimanual(bound, shape, samples, values, nullptr);
    const auto first_sample = std::uint32_t(out.poses.size());
    out.poses.insert(out.poses.end(), samples.begin(), samples.end());
    for (std::uint32_t k = 0; k < samples.size(); ++k) {
      for (const std::size_t u : unimanual_labels) {
        const double c = values[k * n + u];
        if (c >= threshold)
          out.affordances.push_back({std::uint32_t(u), index, first_sample + k, Extraction::kNone, c});
      }
    }
  }

  // Pairs of the primitive's pair samples within the hands' window (bounded by the pair grasp
  // when every bimanual label asked for is), at most max_pairs evenly strided, and the bimanual
  // labels at or above the threshold on each.
  void bimanual(const Primitive& p, std::uint32_t index, const ShapeQuery& shape,
                const CompiledHierarchy::Bound& bound, Extraction& out) {
    pair_samples.clear();
    sample_poses(p, index, pair_params, pair_samples, cropped ? &near : nullptr);
    out.stats.pair_samples += pair_samples.size();
    const auto first_pair_sample = std::uint32_t(out.poses.size());
    out.poses.insert(out.poses.end(), pair_samples.begin(), pair_samples.end());
    evaluate_unimanual(bound, shape, pair_samples, pair_unimanual, &hands);
    const std::size_t m = pair_samples.size();
    grasp.assign(m, 0.0);
    candidates.clear();
    positions.resize(m);
    for (std::uint32_t k = 0; k < m; ++k) {
      positions[k] = hands[k].t;
      if (!bounded.empty()) grasp[k] = std::max(pair_unimanual[k * n + pl], pair_unimanual[k * n + pr]);
      if (!unbounded.empty() || grasp[k] >= threshold) candidates.push_back(k);
    }
    pairs.clear();
    if (unbounded.empty()) {
      pairs_in_window(
          positions, candidates, low, high,
          [&](std::uint32_t i, std::uint32_t j) { return grasp[i] * grasp[j] >= threshold; }, pairs);
    } else {
      for (std::uint32_t i = 0; i < m; ++i) {
        for (std::uint32_t j = i + 1; j < m; ++j) pairs.emplace_back(i, j);
      }
    }
    out.stats.pairs_in_window += pairs.size();
    const std::size_t stride =
        std::max<std::size_t>(1, (pairs.size() + x.params_.max_pairs - 1) / x.params_.max_pairs);
    for (std::size_t q = 0; q < pairs.size(); q += stride) {
      const auto [i, j] = pairs[q];
      ++out.stats.pairs_evaluated;
      x.compiled_.bimanual(bound, &pair_unimanual[i * n], &pair_unimanual[j * n], hands[i], hands[j],
                           threshold, pair_values.data(), &memo);
      for (const auto* which : {&bounded, &unbounded}) {
        for (const std::size_t b : *which) {
          const double c = pair_values[b];
          if (c >= threshold)
            out.affordances.push_back(
                {std::uint32_t(b), index, first_pair_sample + i, first_pair_sample + j, c});
        }
      }
    }
    out.stats.pairs_skipped_by_cap += pairs.size() - (pairs.size() + stride - 1) / stride;
  }

  const Extractor& x;
  const std::size_t n;
  const double threshold;
  const bool cropped;
  const SampleRegion near, far;
  std::vector<std::size_t> unimanual_labels, bounded, unbounded;
  std::size_t pl = 0, pr = 0;
  double low = 0.0, high = 0.0;
  ExtractionParams pair_params, far_params;

  std::vector<PoseSample> samples, pair_samples;
  std::vector<double> values, pair_unimanual, pair_values;
  std::vector<Vector3d> positions;
  std::vector<CompiledHierarchy::Hand> hands;
  std::vector<double> grasp;
  std::vector<std::uint32_t> candidates;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  CompiledHierarchy::TermMemo memo;
};

void Extractor::extract(const std::vector<Primitive>& primitives, Extraction& out,
                        const std::vector<std::string>& labels, const Eigen::Vector2d& action_centre,
                        const Eigen::AlignedBox3d* focus) const {
  out.labels = hierarchy_.labels();
  out.poses.clear();
  out.affordances.clear();
  out.stats = {};
  Pass pass(*this, labels, action_centre, focus);
  for (std::uint32_t index = 0; index < primitives.size(); ++index)
    pass.primitive(primitives[index], index, out);
}

}  // namespace afford::affordance_hierarchy
