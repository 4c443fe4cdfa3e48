// Cylinders and spheres among what the planes leave (whole-body paper II, "RANSAC"): connected,
// depth-continuous segments of the pixels outside planes (and of narrow plane strips, which is how
// a cylinder's surface looks at the scale of a cell), each fitted by RANSAC with normals (PCL's
// SAC models, deterministic: PCL seeds its generator with a constant) and refined by least
// squares over the inliers. A cylinder whose cross-section two planes explain better than its
// circle (a box's edge) is refused.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "afford/common/point_cloud.hpp"
#include "afford/perception/depth_model.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/perception/surface_geometry.hpp"

namespace afford::perception {

struct CurvedPrimitiveParams {
  std::size_t min_segment_points = 300;
  double narrow_plane_width = 0.015;  // planes whose in-plane minor std dev is below this [m] are re-examined
  double max_neighbour_distance = 0.02;  // segment growing: 3D step between neighbouring pixels [m]
  int normal_step = 3;                   // normals from neighbours this many pixels away
  double distance_threshold = 0.008;     // RANSAC inlier band [m]
  // PCL adds weight * angle [rad] to the (1 - weight) * distance [m]: a weight of 0.1 spends
  // the whole band on 3 degrees of normal noise.
  double normal_distance_weight = 0.02;
  // A fit must explain min_inlier_fraction w of its segment; RANSAC draws 2 points (with
  // normals) per model, so it misses such a model after k draws with probability (1 - w^2)^k:
  // 3e-20 for w = 0.6 and k = 100. More iterations only cost time on segments with no model.
  int max_iterations = 100;
  // RANSAC runs on at most this many points of a segment (evenly strided); the inliers are then
  // counted over the whole segment. Cost per segment: iterations x sample, not x segment size.
  std::size_t max_sample_points = 600;
  double min_radius = 0.015, max_radius = 0.15;  // cylinders [m]; mOSD cans: 3.5-6 cm
  double sigma_1m = 0.0015;                      // depth noise at 1 m [m]: flatter segments are not examined
  double min_inlier_fraction = 0.6;
  // A cylinder is refused when two planes parallel to its axis (a crease: a box's edge) fit its
  // inliers' cross-section with an RMS distance below this share of its circle's. On the mOSD
  // learn frames the ratio is 0.34-0.55 for the cylinders fitted to box edges and table strips
  // and above 0.78 for those on cans: 0.7 lies in the gap.
  double max_crease_ratio = 0.7;
  // Region growing on the surface samples (when find() gets them), whole-body paper II
  // "Surface segmentation": neighbours join when their normals are within this angle ...
  double max_normal_angle_deg = 25.0;  // a 3 cm can turns 23 deg between samples 1.2 cm apart
  // ... their surface variations (curvature from C's eigenvalues) differ by less than this ...
  double max_variation_difference = 0.05;
  // ... Theta holds (scaled by the sample step) and |delta| < w(u).

  template <class Visitor>
  void visit(Visitor& v) {
    v("min_segment_points", min_segment_points, "smallest segment worth a fit");
    v("narrow_plane_width", narrow_plane_width, "planes narrower than this (std dev, m) are re-examined");
    v("max_neighbour_distance", max_neighbour_distance, "segment growing: 3D step between pixels [m]");
    v("normal_step", normal_step, "normals from neighbours this many pixels away");
    v("distance_threshold", distance_threshold, "RANSAC inlier band [m]");
    v("normal_distance_weight", normal_distance_weight, "weight of the normal angle in the RANSAC distance");
    v("max_iterations", max_iterations, "RANSAC iterations");
    v("max_sample_points", max_sample_points, "RANSAC sees at most this many points of a segment");
    v("min_radius", min_radius, "smallest cylinder/sphere radius [m]");
    v("max_radius", max_radius, "largest cylinder/sphere radius [m]");
    v("min_inlier_fraction", min_inlier_fraction, "a fit must explain this share of its segment");
    v("max_crease_ratio", max_crease_ratio,
      "refuse a cylinder whose cross-section two planes fit with an RMS below this share of its circle's (0: "
      "off)");
    v("sigma_1m", sigma_1m, "depth noise at 1 m [m]; segments flatter than 2 sigma(z) are skipped");
    v("max_normal_angle_deg", max_normal_angle_deg, "region growing: normal angle between neighbours [deg]");
    v("max_variation_difference", max_variation_difference, "region growing: surface variation difference");
  }
};

struct CurvedPrimitive {
  enum class Type { Cylinder, Sphere } type = Type::Cylinder;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // cylinder: on the axis; sphere: centre
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // cylinders
  double radius = 0.0;
  std::vector<std::uint32_t> pixels;  // inliers, row-major pixel indices
};

namespace detail {
struct CurvedWorkspace;
}

// Keeps its working buffers from frame to frame; PCL's RANSAC, which it calls per segment,
// allocates its own. One finder per thread; a copy gets buffers of its own.
class CurvedPrimitiveFinder {
 public:
  explicit CurvedPrimitiveFinder(const CurvedPrimitiveParams& params = {},
                                 const DepthModel& model = DepthModel());
  CurvedPrimitiveFinder(const CurvedPrimitiveFinder& other);
  CurvedPrimitiveFinder& operator=(const CurvedPrimitiveFinder& other);
  ~CurvedPrimitiveFinder();
  // `planes` is updated: narrow planes that turn out to be parts of a cylinder or sphere are removed.
  // With `surface` (estimated at least on the candidate pixels: outside planes and on narrow
  // planes), segments come from region growing on its samples and RANSAC uses its normals;
  // without, from depth-continuous flood fill with window normals.
  // `narrow`, when given, is narrow_planes(cloud, planes) computed already.
  void find(const cloud::Cloud& cloud, PlaneSegmentation& planes, std::vector<CurvedPrimitive>& out,
            const SurfaceGeometry* surface = nullptr, const std::vector<bool>* narrow = nullptr) const;
  // Per plane: whether it is narrow (its in-plane minor spread below narrow_plane_width), i.e. a
  // candidate part of a cylinder.
  void narrow_planes(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                     std::vector<bool>& narrow) const;

 private:
  void grow_on_surface(const cloud::Cloud& cloud, const SurfaceGeometry& surface,
                       detail::CurvedWorkspace& ws) const;
  // find()'s stages.
  void flood_segments(const cloud::Cloud& cloud, const PlaneSegmentation& planes,
                      detail::CurvedWorkspace& ws) const;
  bool fit_segment(const cloud::Cloud& cloud, const SurfaceGeometry* surface, std::size_t index,
                   detail::CurvedWorkspace& ws, CurvedPrimitive& primitive) const;
  void grow_primitive(const cloud::Cloud& cloud, const PlaneSegmentation& planes, detail::CurvedWorkspace& ws,
                      CurvedPrimitive& primitive) const;
  static void drop_covered_planes(PlaneSegmentation& planes, const std::vector<bool>& narrow,
                                  detail::CurvedWorkspace& ws);
  CurvedPrimitiveParams params_;
  DepthModel model_;
  std::unique_ptr<detail::CurvedWorkspace> workspace_;
};

// Least-squares-refined RANSAC cylinder through `pixels` of an organized cloud (the ground truth
// of the evaluation uses it on labelled points). False when no cylinder fits.
bool fit_cylinder(const cloud::Cloud& cloud, const std::vector<std::uint32_t>& pixels,
                  const CurvedPrimitiveParams& params, CurvedPrimitive& out);

}  // namespace afford::perception
