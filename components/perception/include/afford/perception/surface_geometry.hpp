// Normals, curvature and principal curvatures of an organized cloud.
//
// Normals follow the whole-body paper (II, "Normal estimation", eqs. 5-7): the covariance of a
// point's neighbourhood A(u) = {x_v : |x_u - x_v| < w(u)} (eq. 7), each neighbour weighted by the
// Epanechnikov kernel Upsilon = 1 - (|delta| / w)^2 and by the surface continuity Theta (eq. 3),
//   C(x_u) = 1/|A(u)| sum_v Theta Upsilon delta delta^T        (eq. 6, delta = x_u - x_v)
// with the adaptive bandwidth w(u) = sum_j a_j Gamma(Psi(u))^j (eq. 5), a polynomial of the layer
// range Gamma (eq. 2): the neighbourhood grows with the depth quantization, so a normal averages
// over the same number of layers near and far.
//
// Principal curvatures and directions follow the fusion paper (III-A1): a quadric
// h = c0 a^2 + c1 ab + c2 b^2 + c3 a + c4 b + c5 fitted (Epanechnikov-weighted least squares) to
// the neighbourhood in the tangent frame of the normal; the shape operator I^-1 II of its first
// and second fundamental forms gives kappa_min <= kappa_max and their directions. Normals point
// towards the camera, so a convex surface facing it has kappa_min < 0 (the fusion paper's
// convention, kappa_- <= 0 for graspable convex objects): a sphere of radius r gives -1/r twice,
// a cylinder -1/r around it and 0 along its axis.
//
// Theta between pixels several apart: the paper's Theta (layers at most 2 apart) holds between
// neighbouring pixels; for a neighbour k pixels away we require it between each sample and the
// previous one along the line to u, with the allowance scaled by the pixel step — a tilted plane
// stays one surface, a depth jump anywhere between u and v cuts v off.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "afford/common/cloud_intrinsics.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/perception/depth_model.hpp"

namespace afford::perception {

struct SurfaceGeometryParams {
  int stride = 4;  // estimate at every stride-th pixel of every stride-th row (4: 160x120 of a VGA frame)
  // w(u) = a0 + a1 Gamma + a2 Gamma^2 + a3 Gamma^3 [m] (eq. 5). The paper gives no values. With
  // a Kinect's Gamma = 7.5 mm at 1 m, a0 = 8 mm and a1 = 2.5 give w = 2.7 cm at 1 m and 1.4 cm at
  // 0.6 m: about 8 layers of depth noise on either side, and 13 px at 525 px focal length.
  double a0 = 0.008, a1 = 2.5, a2 = 0.0, a3 = 0.0;
  int max_window = 12;       // window half-size cap [px]
  int samples_per_side = 4;  // the window is sampled on a (2 k + 1)^2 grid
  int min_neighbours = 8;    // fewer neighbours in A(u): no estimate

  template <class Visitor>
  void visit(Visitor& v) {
    v("stride", stride, "estimate at every stride-th pixel and row");
    v("a0", a0, "bandwidth w = a0 + a1 G + a2 G^2 + a3 G^3 [m], G the layer range (eq. 5)");
    v("a1", a1, "bandwidth: linear coefficient");
    v("a2", a2, "bandwidth: quadratic coefficient [1/m]");
    v("a3", a3, "bandwidth: cubic coefficient [1/m^2]");
    v("max_window", max_window, "window half-size cap [px]");
    v("samples_per_side", samples_per_side, "neighbours sampled on a (2k+1)^2 grid of the window");
    v("min_neighbours", min_neighbours, "smallest neighbourhood that gives an estimate");
  }
};

struct SurfacePoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();         // unit, towards the camera
  Eigen::Vector3f direction_min = Eigen::Vector3f::Zero();  // principal direction of kappa_min
  Eigen::Vector3f direction_max = Eigen::Vector3f::Zero();
  float kappa_min = 0.0f, kappa_max = 0.0f;  // principal curvatures [1/m], kappa_min <= kappa_max
  float variation = 0.0f;  // surface variation lambda_0 / (lambda_0 + lambda_1 + lambda_2) of C
  float footprint = 0.0f;  // surface area this sample stands for [m^2]
  float bandwidth = 0.0f;  // w(u) of eq. 5 at this sample [m]
  bool valid = false;

  float gaussian_curvature() const { return kappa_min * kappa_max; }
};

// Estimates on a grid of (width / stride) x (height / stride) samples.
struct SurfaceGeometry {
  std::uint32_t width = 0, height = 0;  // of the grid
  int stride = 1;
  std::uint32_t cloud_width = 0;
  std::vector<SurfacePoint> points;
  // The cloud pixel (row-major index) of grid sample k.
  std::uint32_t pixel(std::size_t k) const {
    return std::uint32_t((k / width) * stride * cloud_width + (k % width) * stride);
  }
};

class SurfaceEstimator {
 public:
  explicit SurfaceEstimator(const SurfaceGeometryParams& params = {}, const DepthModel& model = DepthModel());

  // Estimates every grid sample; with `skip` (one flag per cloud pixel), flagged pixels are left
  // invalid (the pipeline skips pixels whose plane already gives normal and zero curvature).
  // `focal`: the camera's focal length [px] when known (0: focal_length_of the cloud).
  // Throws InvalidInput for an unorganized cloud.
  void estimate(const cloud::Cloud& cloud, SurfaceGeometry& out,
                const std::vector<std::uint8_t>* skip = nullptr, double focal = 0.0) const;

  // w(u) for a depth z (eq. 5) [m].
  double bandwidth(double z) const;

 private:
  struct Window;  // A(u) of one sample
  // The geometry at pixel (u, v), bandwidth w, into `sp` (left invalid when A(u) is too thin).
  void estimate_at(const cloud::Cloud& cloud, int u, int v, double w, double focal, Window& window,
                   SurfacePoint& sp) const;
  SurfaceGeometryParams params_;
  DepthModel model_;
};

// The camera's focal length: afford/common/cloud_intrinsics.hpp.
using cloud::estimate_focal_length;
using cloud::focal_length_of;

}  // namespace afford::perception
