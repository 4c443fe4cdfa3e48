#include "afford/perception/surface_patches.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "afford/common/error.hpp"

namespace afford::perception {
namespace {

struct Features {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d k = Eigen::Vector3d::UnitY();
  double K = 0.0;
};

// 8 bytes, so the heap moves little; the proposing supervoxel is kept per sample beside it.
struct Candidate {
  float d;
  std::uint32_t sample;
  bool operator>(const Candidate& o) const { return d > o.d; }
};

Eigen::Vector3d colour(const cloud::Cloud& c, std::uint32_t pixel) {
  const auto& p = c.points[pixel];
  return {double(p.r), double(p.g), double(p.b)};
}

Eigen::Vector3d orthonormal_to(const Eigen::Vector3d& z) {
  const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return z.cross(a).normalized();
}

}  // namespace

SurfacePatcher::SurfacePatcher(const SurfacePatchParams& params) : params_(params) {
  require_input(params_.seed_resolution > 0.0, "surface patches: seed_resolution must be > 0, got " +
                                                    std::to_string(params_.seed_resolution));
  require_input(params_.iterations >= 1, "surface patches: iterations must be >= 1");
}

void SurfacePatcher::cluster(const cloud::Cloud& cloud, const SurfaceGeometry& surface,
                             const std::vector<std::uint32_t>& primitive_of_pixel, const Eigen::Vector3d& up_C,
                             std::vector<SurfacePatchResult>& out, std::vector<std::int32_t>* labels) const {
  out.clear();
  const std::size_t n = surface.points.size();
  const int W = int(surface.width), H = int(surface.height);
  const double R = params_.seed_resolution;
  const bool use_colour = cloud.has_color;
  constexpr double kColourDiagonal = 441.67;  // 255 sqrt(3)

  // Every sample's features once, contiguous (the growth evaluates d_aug ~8 times per sample).
  std::vector<Features> features(n);
  std::vector<float> reach2(n, -1.0f);  // squared neighbour distance limit; < 0: invalid sample
  for (std::uint32_t k = 0; k < n; ++k) {
    const SurfacePoint& s = surface.points[k];
    if (!s.valid) continue;
    Features& f = features[k];
    f.t = s.position.cast<double>();
    if (use_colour) f.c = colour(cloud, surface.pixel(k));
    f.n = s.normal.cast<double>();
    f.k = s.direction_min.cast<double>();
    f.K = s.gaussian_curvature();
    // Depth-continuous grid neighbours: closer than three sample spacings (footprint^1/2 is the
    // spacing stretched by the viewing angle).
    reach2[k] = 9.0f * s.footprint;
  }
  auto features_of = [&](std::uint32_t k) { return features[k]; };
  const double alpha = params_.alpha / R, beta = params_.beta / kColourDiagonal;
  const double inverse_k_scale = 1.0 / params_.curvature_scale;
  auto distance = [&](std::uint32_t k, const Features& centre) {
    const Features& f = features[k];
    double d = alpha * (f.t - centre.t).norm();
    if (use_colour) d += beta * (f.c - centre.c).norm();
    d += params_.gamma * (1.0 - std::abs(f.n.dot(centre.n)));
    d += params_.delta * (1.0 - std::abs(f.k.dot(centre.k))) * std::min(1.0, std::abs(f.K - centre.K) * inverse_k_scale);
    return d;
  };
  auto connected = [&](std::uint32_t a, std::uint32_t b) {
    if (reach2[b] < 0.0f) return false;
    return (features[a].t - features[b].t).squaredNorm() <= double(std::max(reach2[a], reach2[b]));
  };

  // Seeds: per cell of a 3D grid of the seed resolution, the sample nearest the cell's centre.
  struct Seed {
    std::uint32_t sample;
    double d2;
  };
  std::unordered_map<std::int64_t, Seed> cells;
  for (std::uint32_t k = 0; k < n; ++k) {
    const SurfacePoint& s = surface.points[k];
    if (!s.valid) continue;
    const Eigen::Vector3d t = s.position.cast<double>() / R;
    const Eigen::Vector3d cell = t.array().floor();
    const std::int64_t key = (std::int64_t(cell.x()) & 0x1FFFFF) | ((std::int64_t(cell.y()) & 0x1FFFFF) << 21) |
                             ((std::int64_t(cell.z()) & 0x1FFFFF) << 42);
    const double d2 = (t - cell - Eigen::Vector3d::Constant(0.5)).squaredNorm();
    auto it = cells.find(key);
    if (it == cells.end()) {
      cells.emplace(key, Seed{k, d2});
    } else if (d2 < it->second.d2) {
      it->second = Seed{k, d2};
    }
  }
  std::vector<std::uint32_t> seeds;
  seeds.reserve(cells.size());
  for (const auto& [key, seed] : cells) seeds.push_back(seed.sample);
  std::sort(seeds.begin(), seeds.end());  // deterministic order, independent of the hash
  std::vector<Features> centres;
  centres.reserve(seeds.size());
  for (auto s : seeds) centres.push_back(features_of(s));

  std::vector<std::int32_t> owner(n, -1);
  std::vector<float> tentative(n);
  std::vector<std::uint32_t> proposer(n);  // the supervoxel behind tentative[k]
  std::vector<Candidate> heap_storage;
  heap_storage.reserve(2 * n);
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  for (int pass = 0; pass < params_.iterations; ++pass) {
    std::fill(owner.begin(), owner.end(), -1);
    std::fill(tentative.begin(), tentative.end(), std::numeric_limits<float>::infinity());
    heap_storage.clear();
    std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> queue(
        std::greater<Candidate>(), std::move(heap_storage));
    for (std::uint32_t sv = 0; sv < seeds.size(); ++sv) {
      tentative[seeds[sv]] = 0.0f;
      proposer[seeds[sv]] = sv;
      queue.push({0.0f, seeds[sv]});
    }
    while (!queue.empty()) {
      const Candidate c = queue.top();
      queue.pop();
      if (owner[c.sample] >= 0 || c.d > tentative[c.sample]) continue;  // taken, or a stale entry
      const std::uint32_t supervoxel = proposer[c.sample];
      owner[c.sample] = std::int32_t(supervoxel);
      const Features& centre = centres[supervoxel];
      const int u = int(c.sample % std::uint32_t(W)), v = int(c.sample / std::uint32_t(W));
      for (int e = 0; e < 8; ++e) {
        const int uu = u + dx[e], vv = v + dy[e];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const std::uint32_t nb = std::uint32_t(vv * W + uu);
        if (owner[nb] >= 0 || !connected(c.sample, nb)) continue;
        if ((features[nb].t - centre.t).squaredNorm() > 4.0 * R * R) continue;
        const float d = float(distance(nb, centre));
        if (d >= tentative[nb]) continue;  // a closer supervoxel already reaches it
        tentative[nb] = d;
        proposer[nb] = supervoxel;
        queue.push({d, nb});
      }
    }
    heap_storage = std::vector<Candidate>();
    if (pass + 1 == params_.iterations) break;
    // Refresh the centres: mean features, the member nearest the mean position as the new seed.
    std::vector<Features> sum(seeds.size());
    std::vector<double> count(seeds.size(), 0.0);
    for (auto& f : sum) f.n = f.k = Eigen::Vector3d::Zero();
    for (std::uint32_t k = 0; k < n; ++k) {
      if (owner[k] < 0) continue;
      const std::size_t sv = std::size_t(owner[k]);
      const Features f = features_of(k);
      sum[sv].t += f.t;
      sum[sv].c += f.c;
      sum[sv].n += f.n.dot(centres[sv].n) >= 0.0 ? f.n : Eigen::Vector3d(-f.n);
      sum[sv].k += f.k.dot(centres[sv].k) >= 0.0 ? f.k : Eigen::Vector3d(-f.k);
      sum[sv].K += f.K;
      count[sv] += 1.0;
    }
    std::vector<double> best(seeds.size(), 1e18);
    for (std::size_t sv = 0; sv < seeds.size(); ++sv) {
      if (count[sv] == 0.0) continue;
      centres[sv].t = sum[sv].t / count[sv];
      centres[sv].c = sum[sv].c / count[sv];
      if (sum[sv].n.norm() > 1e-9) centres[sv].n = sum[sv].n.normalized();
      if (sum[sv].k.norm() > 1e-9) centres[sv].k = sum[sv].k.normalized();
      centres[sv].K = sum[sv].K / count[sv];
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      if (owner[k] < 0) continue;
      const std::size_t sv = std::size_t(owner[k]);
      const double d = (surface.points[k].position.cast<double>() - centres[sv].t).squaredNorm();
      if (d < best[sv]) best[sv] = d, seeds[sv] = k;
    }
  }

  // Averaged features per supervoxel.
  struct Accumulator {
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), k = Eigen::Vector3d::Zero(),
                    kmax = Eigen::Vector3d::Zero();
    double kappa_min = 0, kappa_max = 0, K = 0, area = 0;
    std::uint32_t count = 0;
    std::unordered_map<std::uint32_t, std::uint32_t> primitives;
  };
  std::vector<Accumulator> acc(seeds.size());
  for (std::uint32_t k = 0; k < n; ++k) {
    if (owner[k] < 0) continue;
    const std::size_t sv = std::size_t(owner[k]);
    const SurfacePoint& s = surface.points[k];
    Accumulator& a = acc[sv];
    const Eigen::Vector3d nk = s.normal.cast<double>(), dk = s.direction_min.cast<double>(),
                          mk = s.direction_max.cast<double>();
    a.t += s.position.cast<double>();
    a.n += nk.dot(centres[sv].n) >= 0.0 ? nk : Eigen::Vector3d(-nk);
    a.k += dk.dot(centres[sv].k) >= 0.0 ? dk : Eigen::Vector3d(-dk);
    const Eigen::Vector3d ref_max = centres[sv].n.cross(centres[sv].k);
    a.kmax += mk.dot(ref_max) >= 0.0 ? mk : Eigen::Vector3d(-mk);
    a.kappa_min += s.kappa_min;
    a.kappa_max += s.kappa_max;
    a.K += s.gaussian_curvature();
    a.area += s.footprint;
    ++a.count;
    if (!primitive_of_pixel.empty()) {
      const std::uint32_t id = primitive_of_pixel[surface.pixel(k)];
      if (id != 0xFFFFFFFFu) ++a.primitives[id];
    }
  }
  std::vector<std::int32_t> index_of(seeds.size(), -1);
  const Eigen::Vector3d up = up_C.norm() > 1e-9 ? Eigen::Vector3d(up_C.normalized()) : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
  for (std::size_t sv = 0; sv < seeds.size(); ++sv) {
    const Accumulator& a = acc[sv];
    if (a.count < params_.min_samples || a.n.norm() < 1e-9) continue;
    SurfacePatchResult p;
    const double c = double(a.count);
    p.centroid = a.t / c;
    p.normal = a.n.normalized();
    if (p.normal.dot(p.centroid) > 0.0) p.normal = -p.normal;  // towards the camera
    Eigen::Vector3d y = a.k - a.k.dot(p.normal) * p.normal;
    y = y.norm() > 1e-6 ? Eigen::Vector3d(y.normalized()) : orthonormal_to(p.normal);
    const double up_dot = y.dot(up);
    if (std::abs(up_dot) > 0.1 ? up_dot < 0.0 : y.x() < 0.0) y = -y;
    const Eigen::Vector3d x = y.cross(p.normal);
    Eigen::Matrix3d Rm;
    Rm.col(0) = x;
    Rm.col(1) = y;
    Rm.col(2) = p.normal;
    p.local_curvature_frame = geometry::Pose3(Rm, p.centroid);
    p.direction_min = y;
    p.direction_max = x;
    p.kappa_min = a.kappa_min / c;
    p.kappa_max = a.kappa_max / c;
    p.gaussian_curvature = a.K / c;
    p.area = a.area;
    p.radius = std::sqrt(a.area / M_PI);
    p.sample_count = a.count;
    std::uint32_t best = 0;
    for (const auto& [id, votes] : a.primitives) {
      if (votes * 2 > a.count && votes > best) best = votes, p.primitive_id = id;
    }
    p.id = std::uint32_t(out.size() + 1);
    index_of[sv] = std::int32_t(out.size());
    out.push_back(p);
  }
  if (labels != nullptr) {
    labels->assign(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
      if (owner[k] >= 0) (*labels)[k] = index_of[std::size_t(owner[k])];
    }
  }
}

void transform_patches(std::vector<SurfacePatchResult>& patches, const geometry::Pose3& X_WC) {
  const Eigen::Matrix3d R = X_WC.rotation_matrix();
  for (auto& p : patches) {
    p.centroid = X_WC * p.centroid;
    p.normal = R * p.normal;
    p.direction_min = R * p.direction_min;
    p.direction_max = R * p.direction_max;
    p.local_curvature_frame = X_WC * p.local_curvature_frame;
  }
}

}  // namespace afford::perception
