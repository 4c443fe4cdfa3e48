#include "afford/perception/surface_patches.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "afford/common/error.hpp"

namespace afford::perception {
namespace {

// A sample's features for d_aug, in float (the growth evaluates d_aug ~8 times per sample).
struct Features {
  Eigen::Vector3f t = Eigen::Vector3f::Zero();  // position
  Eigen::Vector3f c = Eigen::Vector3f::Zero();  // colour
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f k = Eigen::Vector3f::UnitY();  // direction of minimal curvature
  float K = 0.0f;                                // Gaussian curvature
  float reach2 = -1.0f;                          // squared neighbour distance limit; < 0: invalid sample
};

struct Candidate {
  float d;
  std::uint32_t sample;
};

// The growth's priority queue: a bucket queue over d_aug in steps of 1/kScale (d_aug is at most
// 2 alpha + beta + gamma + delta = 25 with the paper's weights; larger values share the last
// bucket). Push and pop are O(1), where a binary heap of the 10^5 candidates a frame pushes takes
// ~16 levels a pop; candidates within one step of each other leave in last-in first-out order,
// an error of at most 1/kScale in d_aug. A pushed d may lie below the last popped one (d_aug is
// the distance to the supervoxel's centre, not a path length), so the cursor moves back.
class CandidateQueue {
 public:
  static constexpr int kBuckets = 8192;
  static constexpr float kScale = 256.0f;  // buckets per unit of d_aug: [0, 32)

  void clear() {
    head_.assign(kBuckets, kNil);
    entries_.clear();
    cursor_ = kBuckets;
    size_ = 0;
  }
  bool empty() const { return size_ == 0; }
  void push(float d, std::uint32_t sample) {
    const int b = std::min(kBuckets - 1, int(d * kScale));
    entries_.push_back({{d, sample}, head_[std::size_t(b)]});
    head_[std::size_t(b)] = std::uint32_t(entries_.size() - 1);
    cursor_ = std::min(cursor_, b);
    ++size_;
  }
  Candidate pop() {  // the queue must not be empty
    while (head_[std::size_t(cursor_)] == kNil) ++cursor_;
    Entry& e = entries_[head_[std::size_t(cursor_)]];
    head_[std::size_t(cursor_)] = e.next;
    --size_;
    return e.candidate;
  }

 private:
  static constexpr std::uint32_t kNil = 0xFFFFFFFFu;
  struct Entry {
    Candidate candidate;
    std::uint32_t next;  // the next entry of its bucket
  };
  std::vector<std::uint32_t> head_;  // per bucket: its last pushed entry
  std::vector<Entry> entries_;       // every push of a pass, in order
  int cursor_ = kBuckets;            // no bucket below it holds an entry
  std::size_t size_ = 0;
};

Eigen::Vector3d orthonormal_to(const Eigen::Vector3d& z) {
  const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return z.cross(a).normalized();
}

}  // namespace

namespace detail {

// The patcher's buffers, kept from frame to frame: a frame like the last allocates nothing.
struct PatchWorkspace {
  struct Accumulator {
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(),
                    k = Eigen::Vector3d::Zero(), kmax = Eigen::Vector3d::Zero();
    double kappa_min = 0.0, kappa_max = 0.0, K = 0.0, area = 0.0;
    std::uint32_t count = 0;
    std::uint32_t candidate = 0xFFFFFFFFu, votes = 0;  // Boyer-Moore majority vote over the primitive ids
  };
  std::vector<Features> features;
  // Seeds: a hash of the 3D grid cells of the seed resolution (open addressing, keys packed),
  // each with the sample nearest the cell's centre.
  std::vector<std::int64_t> cell_keys;
  std::vector<std::uint32_t> cell_sample;
  std::vector<float> cell_d2;
  std::vector<std::uint32_t> seeds;
  std::vector<Features> centres;
  std::vector<std::int32_t> owner;
  std::vector<float> tentative;
  std::vector<std::uint32_t> proposer;  // the supervoxel behind tentative[k]
  CandidateQueue queue;
  std::vector<Accumulator> acc;
  std::vector<float> best;
  std::vector<std::int32_t> index_of;
};

}  // namespace detail

SurfacePatcher::SurfacePatcher(const SurfacePatchParams& params)
    : params_(params), workspace_(std::make_unique<detail::PatchWorkspace>()) {
  require_input(params_.seed_resolution > 0.0, "surface patches: seed_resolution must be > 0, got " +
                                                   std::to_string(params_.seed_resolution));
  require_input(params_.iterations >= 1, "surface patches: iterations must be >= 1");
}

SurfacePatcher::SurfacePatcher(const SurfacePatcher& other)
    : params_(other.params_), workspace_(std::make_unique<detail::PatchWorkspace>()) {}

SurfacePatcher& SurfacePatcher::operator=(const SurfacePatcher& other) {
  params_ = other.params_;
  return *this;
}

SurfacePatcher::~SurfacePatcher() = default;

namespace {

// One frame's clustering: the stages of SurfacePatcher::cluster in the patcher's kept buffers.
class PatchFrame {
 public:
  PatchFrame(const cloud::Cloud& cloud, const SurfaceGeometry& surface, const SurfacePatchParams& params,
             detail::PatchWorkspace& ws)
      : cloud_(cloud),
        surface_(surface),
        params_(params),
        ws(ws),
        n(surface.points.size()),
        W(int(surface.width)),
        H(int(surface.height)),
        R(params.seed_resolution),
        use_colour(cloud.has_color),
        alpha(float(params.alpha / R)),
        beta(float(params.beta / kColourDiagonal)),
        gamma(float(params.gamma)),
        delta(float(params.delta)),
        inverse_k_scale(float(1.0 / params.curvature_scale)) {}

  void compute_features();
  void pick_seeds();
  void grow();             // one pass of the competitive growth from the current seeds
  void refresh_centres();  // mean features; the member nearest the mean position as the new seed
  void accumulate(const std::vector<std::uint32_t>& primitive_of_pixel);
  void emit(const Eigen::Vector3d& up_C, std::vector<SurfacePatchResult>& out,
            std::vector<std::int32_t>* labels);

 private:
  static constexpr double kColourDiagonal = 441.67;  // 255 sqrt(3)
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  // d_aug of a sample from a supervoxel's centre (header).
  float distance(const Features& f, const Features& centre) const {
    float d = alpha * (f.t - centre.t).norm();
    if (use_colour) d += beta * (f.c - centre.c).norm();
    d += gamma * (1.0f - std::abs(f.n.dot(centre.n)));
    d += delta * (1.0f - std::abs(f.k.dot(centre.k))) *
         std::min(1.0f, std::abs(f.K - centre.K) * inverse_k_scale);
    return d;
  }
  static bool connected(const Features& a, const Features& b) {
    if (b.reach2 < 0.0f) return false;
    return (a.t - b.t).squaredNorm() <= std::max(a.reach2, b.reach2);
  }

  const cloud::Cloud& cloud_;
  const SurfaceGeometry& surface_;
  const SurfacePatchParams& params_;
  detail::PatchWorkspace& ws;
  const std::size_t n;
  const int W, H;
  const double R;
  const bool use_colour;
  const float alpha, beta, gamma, delta, inverse_k_scale;
  std::vector<Features>& features = ws.features;
  std::vector<std::uint32_t>& seeds = ws.seeds;
  std::vector<Features>& centres = ws.centres;
  std::vector<std::int32_t>& owner = ws.owner;
  std::vector<detail::PatchWorkspace::Accumulator>& acc = ws.acc;
};

// Every sample's features once, contiguous.
void PatchFrame::compute_features() {
  features.assign(n, Features{});
  for (std::uint32_t k = 0; k < n; ++k) {
    const SurfacePoint& s = surface_.points[k];
    if (!s.valid) continue;
    Features& f = features[k];
    f.t = s.position;
    if (use_colour) {
      const auto& p = cloud_.points[surface_.pixel(k)];
      f.c = Eigen::Vector3f(float(p.r), float(p.g), float(p.b));
    }
    f.n = s.normal;
    f.k = s.direction_min;
    f.K = s.gaussian_curvature();
    // Depth-continuous grid neighbours: closer than three sample spacings (footprint^1/2 is the
    // spacing stretched by the viewing angle).
    f.reach2 = 9.0f * s.footprint;
  }
}

// Seeds: per cell of a 3D grid of the seed resolution, the sample nearest the cell's centre.
void PatchFrame::pick_seeds() {
  std::size_t slots = 64;
  while (slots < 2 * n) slots *= 2;
  constexpr std::int64_t kEmpty = std::numeric_limits<std::int64_t>::min();
  ws.cell_keys.assign(slots, kEmpty);
  ws.cell_sample.resize(slots);
  ws.cell_d2.resize(slots);
  for (std::uint32_t k = 0; k < n; ++k) {
    const SurfacePoint& s = surface_.points[k];
    if (!s.valid) continue;
    const Eigen::Vector3d t = s.position.cast<double>() / R;
    const Eigen::Vector3d cell = t.array().floor();
    const std::int64_t key = (std::int64_t(cell.x()) & 0x1FFFFF) |
                             ((std::int64_t(cell.y()) & 0x1FFFFF) << 21) |
                             ((std::int64_t(cell.z()) & 0x1FFFFF) << 42);
    const float d2 = float((t - cell - Eigen::Vector3d::Constant(0.5)).squaredNorm());
    std::size_t slot = std::size_t((std::uint64_t(key) * 0x9E3779B97F4A7C15ull) >> 20) & (slots - 1);
    while (ws.cell_keys[slot] != kEmpty && ws.cell_keys[slot] != key) slot = (slot + 1) & (slots - 1);
    if (ws.cell_keys[slot] == kEmpty) {
      ws.cell_keys[slot] = key;
      ws.cell_sample[slot] = k;
      ws.cell_d2[slot] = d2;
    } else if (d2 < ws.cell_d2[slot]) {
      ws.cell_sample[slot] = k;
      ws.cell_d2[slot] = d2;
    }
  }
  seeds.clear();
  for (std::size_t slot = 0; slot < slots; ++slot) {
    if (ws.cell_keys[slot] != kEmpty) seeds.push_back(ws.cell_sample[slot]);
  }
  std::sort(seeds.begin(), seeds.end());  // deterministic order, independent of the hash
  centres.clear();
  for (auto s : seeds) centres.push_back(features[s]);
}

void PatchFrame::grow() {
  auto& tentative = ws.tentative;
  auto& proposer = ws.proposer;
  auto& queue = ws.queue;
  owner.assign(n, -1);
  tentative.assign(n, std::numeric_limits<float>::infinity());
  proposer.resize(n);
  const float reach_of_centre2 = float(4.0 * R * R);
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  queue.clear();
  for (std::uint32_t sv = 0; sv < seeds.size(); ++sv) {
    tentative[seeds[sv]] = 0.0f;
    proposer[seeds[sv]] = sv;
    queue.push(0.0f, seeds[sv]);
  }
  while (!queue.empty()) {
    const Candidate c = queue.pop();
    if (owner[c.sample] >= 0 || c.d > tentative[c.sample]) continue;  // taken, or a stale entry
    const std::uint32_t supervoxel = proposer[c.sample];
    owner[c.sample] = std::int32_t(supervoxel);
    const Features& centre = centres[supervoxel];
    const Features& here = features[c.sample];
    const int u = int(c.sample % std::uint32_t(W)), v = int(c.sample / std::uint32_t(W));
    for (int e = 0; e < 8; ++e) {
      const int uu = u + dx[e], vv = v + dy[e];
      if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
      const std::uint32_t nb = std::uint32_t(vv * W + uu);
      if (owner[nb] >= 0) continue;
      const Features& f = features[nb];
      if (!connected(here, f)) continue;
      if ((f.t - centre.t).squaredNorm() > reach_of_centre2) continue;
      const float d = distance(f, centre);
      if (d >= tentative[nb]) continue;  // a closer supervoxel already reaches it
      tentative[nb] = d;
      proposer[nb] = supervoxel;
      queue.push(d, nb);
    }
  }
}

void PatchFrame::refresh_centres() {
  acc.assign(seeds.size(), detail::PatchWorkspace::Accumulator{});
  for (std::uint32_t k = 0; k < n; ++k) {
    if (owner[k] < 0) continue;
    const std::size_t sv = std::size_t(owner[k]);
    const Features& f = features[k];
    const Features& centre = centres[sv];
    auto& a = acc[sv];
    a.t += f.t.cast<double>();
    a.c += f.c.cast<double>();
    a.n += (f.n.dot(centre.n) >= 0.0f ? f.n : Eigen::Vector3f(-f.n)).cast<double>();
    a.k += (f.k.dot(centre.k) >= 0.0f ? f.k : Eigen::Vector3f(-f.k)).cast<double>();
    a.K += f.K;
    ++a.count;
  }
  for (std::size_t sv = 0; sv < seeds.size(); ++sv) {
    const auto& a = acc[sv];
    if (a.count == 0) continue;
    const double count = double(a.count);
    Features& centre = centres[sv];
    centre.t = (a.t / count).cast<float>();
    centre.c = (a.c / count).cast<float>();
    if (a.n.norm() > 1e-9) centre.n = a.n.normalized().cast<float>();
    if (a.k.norm() > 1e-9) centre.k = a.k.normalized().cast<float>();
    centre.K = float(a.K / count);
  }
  auto& best = ws.best;
  best.assign(seeds.size(), std::numeric_limits<float>::infinity());
  for (std::uint32_t k = 0; k < n; ++k) {
    if (owner[k] < 0) continue;
    const std::size_t sv = std::size_t(owner[k]);
    const float d = (features[k].t - centres[sv].t).squaredNorm();
    if (d < best[sv]) best[sv] = d, seeds[sv] = k;
  }
}

// Averaged features per supervoxel, and the primitive most of its samples lie on.
void PatchFrame::accumulate(const std::vector<std::uint32_t>& primitive_of_pixel) {
  acc.assign(seeds.size(), detail::PatchWorkspace::Accumulator{});
  for (std::uint32_t k = 0; k < n; ++k) {
    if (owner[k] < 0) continue;
    const std::size_t sv = std::size_t(owner[k]);
    const SurfacePoint& s = surface_.points[k];
    auto& a = acc[sv];
    const Features& centre = centres[sv];
    const Eigen::Vector3f& nk = s.normal;
    const Eigen::Vector3f& dk = s.direction_min;
    const Eigen::Vector3f& mk = s.direction_max;
    a.t += s.position.cast<double>();
    a.n += (nk.dot(centre.n) >= 0.0f ? nk : Eigen::Vector3f(-nk)).cast<double>();
    a.k += (dk.dot(centre.k) >= 0.0f ? dk : Eigen::Vector3f(-dk)).cast<double>();
    const Eigen::Vector3f ref_max = centre.n.cross(centre.k);
    a.kmax += (mk.dot(ref_max) >= 0.0f ? mk : Eigen::Vector3f(-mk)).cast<double>();
    a.kappa_min += s.kappa_min;
    a.kappa_max += s.kappa_max;
    a.K += s.gaussian_curvature();
    a.area += s.footprint;
    ++a.count;
    if (!primitive_of_pixel.empty()) {
      const std::uint32_t id = primitive_of_pixel[surface_.pixel(k)];
      if (id == kNone) continue;
      if (a.votes == 0) {
        a.candidate = id, a.votes = 1;
      } else {
        a.votes += a.candidate == id ? 1 : std::uint32_t(-1);
      }
    }
  }
  // The vote's candidate is the only id that can hold a majority: count its votes.
  for (auto& a : acc) a.votes = 0;
  if (!primitive_of_pixel.empty()) {
    for (std::uint32_t k = 0; k < n; ++k) {
      if (owner[k] < 0) continue;
      auto& a = acc[std::size_t(owner[k])];
      if (a.candidate != kNone && primitive_of_pixel[surface_.pixel(k)] == a.candidate) ++a.votes;
    }
  }
}

void PatchFrame::emit(const Eigen::Vector3d& up_C, std::vector<SurfacePatchResult>& out,
                      std::vector<std::int32_t>* labels) {
  auto& index_of = ws.index_of;
  index_of.assign(seeds.size(), -1);
  const Eigen::Vector3d up =
      up_C.norm() > 1e-9 ? Eigen::Vector3d(up_C.normalized()) : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
  for (std::size_t sv = 0; sv < seeds.size(); ++sv) {
    const auto& a = acc[sv];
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
    p.point_count = a.count;
    if (a.candidate != kNone && 2 * a.votes > a.count) p.primitive_id = a.candidate;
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

}  // namespace

void SurfacePatcher::cluster(const cloud::Cloud& cloud, const SurfaceGeometry& surface,
                             const std::vector<std::uint32_t>& primitive_of_pixel,
                             const Eigen::Vector3d& up_C, std::vector<SurfacePatchResult>& out,
                             std::vector<std::int32_t>* labels) const {
  out.clear();
  PatchFrame frame(cloud, surface, params_, *workspace_);
  frame.compute_features();
  frame.pick_seeds();
  for (int pass = 0; pass < params_.iterations; ++pass) {
    frame.grow();
    if (pass + 1 < params_.iterations) frame.refresh_centres();
  }
  frame.accumulate(primitive_of_pixel);
  frame.emit(up_C, out, labels);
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
