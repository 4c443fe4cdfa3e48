#include "afford/perception/surface_geometry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "afford/common/error.hpp"

namespace afford::perception {
namespace {

constexpr int kMaxSide = 8;  // samples_per_side is clamped to this
constexpr int kGrid = 2 * kMaxSide + 1;

bool finite(const pcl::PointXYZRGBA& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

int sign(int x) { return (x > 0) - (x < 0); }

// The 2x2 shape operator I^-1 II of h(a, b) at the origin, its eigenvalues ascending and their
// directions in the tangent coordinates (a, b).
void principal_curvatures(double hx, double hy, double hxx, double hxy, double hyy, double k[2],
                          Eigen::Vector2d dir[2]) {
  const double E = 1.0 + hx * hx, F = hx * hy, G = 1.0 + hy * hy;
  const double root = std::sqrt(1.0 + hx * hx + hy * hy);
  const double L = hxx / root, M = hxy / root, N = hyy / root;
  const double det = E * G - F * F;
  // W = I^-1 II
  Eigen::Matrix2d W;
  W << (G * L - F * M) / det, (G * M - F * N) / det, (E * M - F * L) / det, (E * N - F * M) / det;
  // Real eigenvalues: W is self-adjoint in the metric I.
  const double tr = W.trace(), dt = W.determinant();
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4.0 - dt));
  k[0] = tr / 2.0 - disc;
  k[1] = tr / 2.0 + disc;
  for (int i = 0; i < 2; ++i) {
    // (W - k I) d = 0: take the row with the larger norm.
    const Eigen::Matrix2d A = W - k[i] * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d r =
        A.row(0).norm() >= A.row(1).norm() ? Eigen::Vector2d(A.row(0)) : Eigen::Vector2d(A.row(1));
    if (r.norm() < 1e-12) {
      dir[i] = i == 0 ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);  // umbilic: any direction
    } else {
      dir[i] = Eigen::Vector2d(-r.y(), r.x()).normalized();
    }
  }
  if (disc < 1e-12) dir[1] = Eigen::Vector2d(-dir[0].y(), dir[0].x());
}

}  // namespace

SurfaceEstimator::SurfaceEstimator(const SurfaceGeometryParams& params, const DepthModel& model)
    : params_(params), model_(model) {
  require_input(params_.stride >= 1,
                "surface geometry: stride must be >= 1, got " + std::to_string(params_.stride));
  require_input(params_.max_window >= 1, "surface geometry: max_window must be >= 1");
  require_input(params_.samples_per_side >= 1, "surface geometry: samples_per_side must be >= 1");
  params_.samples_per_side = std::min(params_.samples_per_side, kMaxSide);
}

double SurfaceEstimator::bandwidth(double z) const {
  std::int32_t layer = model_.layer(z);
  // Outside the model's range: the layer range of the inverse-depth step, 2 step z^2.
  const double g = layer == kNoLayer ? 2.0 * model_.inverse_depth_step() * z * z : model_.layer_range(layer);
  return params_.a0 + g * (params_.a1 + g * (params_.a2 + g * params_.a3));
}

// The window A(u) around one grid sample: the samples reached along lines to u without breaking
// Theta (header), their offsets x_u - x_v and weights Upsilon (eqs. 6-7), and their scatter.
struct SurfaceEstimator::Window {
  std::array<std::int32_t, kGrid * kGrid> layer{};
  std::array<std::uint8_t, kGrid * kGrid> ok{};
  std::array<Eigen::Vector3d, kGrid * kGrid> delta;
  std::array<double, kGrid * kGrid> weight{};
  int side = 0, count = 0;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double weight_sum = 0.0;

  static int cell(int i, int j) { return (j + kMaxSide) * kGrid + (i + kMaxSide); }

  // Rings 1..side of samples `step` pixels apart around pixel (u, v) at x_u, bandwidth w.
  void gather(const pcl::PointCloud<pcl::PointXYZRGBA>& pts, const DepthModel& model, int u, int v, int step,
              const Eigen::Vector3d& xu, double w) {
    const int W = int(pts.width), H = int(pts.height);
    const std::int32_t lu = model.layer(xu.z());
    ok.fill(0);
    layer[cell(0, 0)] = lu;
    ok[cell(0, 0)] = 1;
    count = 0;
    C.setZero();
    weight_sum = 0.0;
    for (int ring = 1; ring <= side; ++ring) {
      for (int j = -ring; j <= ring; ++j) {
        for (int i = -ring; i <= ring; ++i) {
          if (std::max(std::abs(i), std::abs(j)) != ring) continue;
          const int c = cell(i, j);
          const int parent = cell(i - sign(i), j - sign(j));
          if (!ok[parent]) continue;
          const int uu = u + i * step, vv = v + j * step;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const auto& pv = pts[std::size_t(vv) * W + uu];
          if (!finite(pv)) continue;
          const std::int32_t lv = model.layer(pv.z);
          if (lv == kNoLayer || lu == kNoLayer) {
            if (lv != lu) continue;
          } else if (std::abs(lv - layer[parent]) > 2 * step) {
            continue;  // Theta broken between v and its predecessor
          }
          layer[c] = lv;
          ok[c] = 1;
          const Eigen::Vector3d d = xu - Eigen::Vector3d(pv.x, pv.y, pv.z);
          const double r = d.norm() / w;
          if (r >= 1.0) {
            weight[c] = 0.0;  // outside A(u), but later samples may still connect through it
            continue;
          }
          delta[c] = d;
          weight[c] = 1.0 - r * r;  // Upsilon
          C.noalias() += weight[c] * d * d.transpose();
          weight_sum += weight[c];
          ++count;
        }
      }
    }
  }

  // The quadric h(a, b) = q0 a^2 + q1 ab + q2 b^2 + q3 a + q4 b + q5 in the tangent frame
  // (e1, e2, n), weighted by Upsilon, the centre itself with weight 1 (Upsilon(0) = 1).
  Eigen::Matrix<double, 6, 1> quadric(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                      const Eigen::Vector3d& n) const {
    Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (int j = -side; j <= side; ++j) {
      for (int i = -side; i <= side; ++i) {
        const int c = cell(i, j);
        if ((i == 0 && j == 0) || !ok[c] || weight[c] <= 0.0) continue;
        const Eigen::Vector3d q = -delta[c];  // x_v - x_u
        const double a = q.dot(e1), b = q.dot(e2), h = q.dot(n);
        Eigen::Matrix<double, 6, 1> row;
        row << a * a, a * b, b * b, a, b, 1.0;
        AtA.noalias() += weight[c] * row * row.transpose();
        Atb.noalias() += weight[c] * h * row;
      }
    }
    Eigen::Matrix<double, 6, 1> row0;
    row0 << 0, 0, 0, 0, 0, 1;
    AtA += row0 * row0.transpose();
    return AtA.ldlt().solve(Atb);
  }
};

void SurfaceEstimator::estimate(const cloud::Cloud& cloud, SurfaceGeometry& out,
                                const std::vector<std::uint8_t>* skip, double focal) const {
  const auto& pts = cloud.points;
  if (!pts.isOrganized() && !pts.empty()) {
    throw InvalidInput("surface geometry needs an organized cloud (height > 1), got " +
                       std::to_string(pts.width) + "x" + std::to_string(pts.height));
  }
  const int s = params_.stride;
  out.stride = s;
  out.cloud_width = pts.width;
  out.width = pts.width / std::uint32_t(s);
  out.height = pts.height / std::uint32_t(s);
  out.points.assign(std::size_t(out.width) * out.height, SurfacePoint{});
  if (out.points.empty()) return;
  if (skip != nullptr) AFFORD_DEMAND(skip->size() == pts.size());
  focal = focal_length_of(cloud, focal);
  Window window;
  for (std::uint32_t gv = 0; gv < out.height; ++gv) {
    for (std::uint32_t gu = 0; gu < out.width; ++gu) {
      const int u = int(gu) * s, v = int(gv) * s;
      const std::size_t pix = std::size_t(v) * pts.width + u;
      if (skip != nullptr && (*skip)[pix]) continue;
      const auto& pu = pts[pix];
      if (!finite(pu) || pu.z <= 0.0f) continue;
      const double w = bandwidth(pu.z);
      if (!(w > 0.0)) continue;
      estimate_at(cloud, u, v, w, focal, window, out.points[std::size_t(gv) * out.width + gu]);
    }
  }
}

void SurfaceEstimator::estimate_at(const cloud::Cloud& cloud, int u, int v, double w, double focal,
                                   Window& window, SurfacePoint& sp) const {
  const auto& pu = cloud.points[std::size_t(v) * cloud.points.width + u];
  const Eigen::Vector3d xu(pu.x, pu.y, pu.z);
  // In double until clamped: a depth like 1e-40 (finite, positive, absurd) makes the window far
  // larger than an int holds.
  const double pixels = std::ceil(w * focal / pu.z);
  const int radius = pixels >= params_.max_window ? params_.max_window : std::max(1, int(pixels));
  const int k = params_.samples_per_side;
  const int step = std::max(1, (radius + k - 1) / k);
  window.side = std::min(k, radius / step);
  window.gather(cloud.points, model_, u, v, step, xu, w);
  if (window.count < params_.min_neighbours || window.weight_sum <= 0.0) return;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(window.C / double(window.count));
  const Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(xu) > 0.0) n = -n;
  const Eigen::Vector3d e1 = eig.eigenvectors().col(2);
  const Eigen::Vector3d e2 = n.cross(e1);
  const Eigen::Matrix<double, 6, 1> q = window.quadric(e1, e2, n);
  if (!q.allFinite()) return;
  double kappa[2];
  Eigen::Vector2d dir[2];
  principal_curvatures(q(3), q(4), 2.0 * q(0), q(1), 2.0 * q(2), kappa, dir);
  sp.position = xu.cast<float>();
  sp.normal = n.cast<float>();
  for (int t = 0; t < 2; ++t) {
    // Tangent vector of the quadric's parametrization: a r_a + b r_b, r_a = e1 + hx n.
    const Eigen::Vector3d d3 = (dir[t].x() * (e1 + q(3) * n) + dir[t].y() * (e2 + q(4) * n)).normalized();
    (t == 0 ? sp.direction_min : sp.direction_max) = d3.cast<float>();
  }
  sp.kappa_min = float(kappa[0]);
  sp.kappa_max = float(kappa[1]);
  const double total = ev.sum();
  sp.variation = total > 0.0 ? float(ev(0) / total) : 0.0f;
  const double pixel = double(params_.stride) * pu.z / focal;
  sp.footprint = float(pixel * pixel / std::max(0.2, std::abs(n.dot(xu.normalized()))));
  sp.bandwidth = float(w);
  sp.valid = true;
}

}  // namespace afford::perception
