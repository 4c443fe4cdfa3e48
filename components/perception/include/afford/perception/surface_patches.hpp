// Surface patches for hypothesis fusion (fusion paper III-A2): supervoxels grown over the surface
// samples with the curvature-augmented feature distance
//   d_aug = alpha |t2 - t1| + beta |c2 - c1| + gamma (1 - |n1.n2|)
//         + delta (1 - |k1.k2|) |K2 - K1|
// (t position, c colour, n normal, k direction of minimal curvature, K Gaussian curvature), each
// term normalized to the same scale as in the paper (|t| by the seed resolution, |c| by the RGB
// cube's diagonal, |K| by K_scale, clamped to 1) and alpha = beta = gamma = delta (the paper's
// 5 each; only their ratios matter).
//
// Why our own clustering and not pcl::SupervoxelClustering: PCL's distance is a private member
// that cannot take d_aug (the paper patched PCL's source), and PCL voxelizes the cloud into an
// octree, discarding the organized neighbourhood and costing ~100 ms a frame on 640x480. This is
// VCCS (Papon et al.) on the organized grid instead: seeds on a 3D grid of the seed resolution,
// then competitive flow-constrained growth over depth-continuous neighbours (a sample joins the
// supervoxel closest in d_aug that reaches it, within 2 seed resolutions of the centre), centres
// refreshed and the growth repeated.
//
// Each patch carries the averaged features and its Local Curvature Frame (III-B2): z = mean
// normal, y = mean direction of minimal curvature (projected onto the tangent plane, its sign
// chosen to point up, else to the camera's right), x = y cross z.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/domain/surface_patch.hpp"
#include "afford/perception/surface_geometry.hpp"

namespace afford::perception {

struct SurfacePatchParams {
  double seed_resolution = 0.05;                             // [m]
  double alpha = 5.0, beta = 5.0, gamma = 5.0, delta = 5.0;  // fusion paper IV: 5 each
  double curvature_scale = 1.0 / (0.03 * 0.03);              // K normalization [1/m^2]: a 3 cm sphere's K
  std::size_t min_samples = 12;                              // smaller supervoxels are dropped
  int iterations = 2;                                        // growth passes, centres refreshed in between

  template <class Visitor>
  void visit(Visitor& v) {
    v("seed_resolution", seed_resolution, "supervoxel seed spacing [m]");
    v("alpha", alpha, "d_aug weight of position");
    v("beta", beta, "d_aug weight of colour");
    v("gamma", gamma, "d_aug weight of normal");
    v("delta", delta, "d_aug weight of minimal-curvature direction x Gaussian curvature");
    v("curvature_scale", curvature_scale, "Gaussian curvature normalization [1/m^2]");
    v("min_samples", min_samples, "smallest supervoxel kept [surface samples]");
    v("iterations", iterations, "growth passes");
  }
};

// A patch as perception computes it: the domain's patch (what is published) and its mean
// Gaussian curvature.
struct SurfacePatchResult : domain::SurfacePatch {
  double gaussian_curvature = 0.0;
};

namespace detail {
struct PatchWorkspace;
}

// Keeps its working buffers from frame to frame: in steady state a frame allocates nothing but
// what `out` and `labels` need to grow. One patcher per thread; a copy gets buffers of its own.
class SurfacePatcher {
 public:
  explicit SurfacePatcher(const SurfacePatchParams& params = {});
  SurfacePatcher(const SurfacePatcher& other);
  SurfacePatcher& operator=(const SurfacePatcher& other);
  ~SurfacePatcher();
  // `primitive_of_pixel`: per cloud pixel the id of the primitive it belongs to, or 0xFFFFFFFF
  // (may be empty). `up_C`: the up-vector in the cloud's frame, for the LCF's sign.
  // `labels` (optional): per grid sample the index of its patch in `out`, or -1.
  void cluster(const cloud::Cloud& cloud, const SurfaceGeometry& surface,
               const std::vector<std::uint32_t>& primitive_of_pixel, const Eigen::Vector3d& up_C,
               std::vector<SurfacePatchResult>& out, std::vector<std::int32_t>* labels = nullptr) const;

 private:
  SurfacePatchParams params_;
  std::unique_ptr<detail::PatchWorkspace> workspace_;
};

// Expresses patches (frame C) in the world frame.
void transform_patches(std::vector<SurfacePatchResult>& patches, const geometry::Pose3& X_WC);

}  // namespace afford::perception
