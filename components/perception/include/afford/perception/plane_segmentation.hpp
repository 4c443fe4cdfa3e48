// Planes from an organized cloud without a kd-tree (DESIGN.md, "What the fastest peers do"):
// the image is cut into cells, each cell fitted from running sums (a plane's PCA is a 3x3
// eigenproblem on the sums of x, y, z and their products), planar cells grown into regions on the
// cell grid, coplanar regions merged, and the regions' boundary pixels refined by a flood fill
// that checks plane distance and depth continuity (the depth model's Theta, eq. 3).
//
// Thresholds scale with the sensor's depth noise sigma(z) = sigma_1m * z^2 (structured light:
// disparity noise maps to depth noise growing with z^2).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "afford/common/point_cloud.hpp"
#include "afford/perception/depth_model.hpp"

namespace afford::perception {

struct PlaneSegmentationParams {
  int cell_size = 8;                 // cells of cell_size x cell_size pixels
  double min_valid_fraction = 0.75;  // a cell needs this share of measured pixels
  double sigma_1m = 0.0015;          // depth noise at 1 m [m]; sigma(z) = sigma_1m z^2
  // Planar cell: RMS plane distance < this * sigma(z). 64 points on a plane scatter with an RMS
  // of ~sigma(z); the iso-disparity staircase of a steep face adds up to a layer / sqrt(12).
  double cell_planarity = 2.0;
  double max_normal_angle_deg = 12.0;  // growing: cell normal vs region normal
  double max_plane_distance = 4.0;     // growing and refinement: distance < this * sigma(z)
  int min_region_cells = 4;            // smaller regions are dropped
  // Planes whose normal lies further than this from the ray to their centroid are veils (below).
  double max_incidence_deg = 80.0;
  double merge_angle_deg = 5.0;    // coplanar regions: normals within this angle ...
  double merge_offset = 0.015;     // ... and plane offsets within this [m] ...
  int merge_apart_min_cells = 64;  // ... and, unless they touch, both of at least this many cells

  template <class Visitor>
  void visit(Visitor& v) {
    v("cell_size", cell_size, "cell edge [px]");
    v("min_valid_fraction", min_valid_fraction, "share of measured pixels a cell needs");
    v("sigma_1m", sigma_1m, "depth noise at 1 m [m]; sigma(z) = sigma_1m z^2");
    v("cell_planarity", cell_planarity, "planar cell: RMS plane distance < this * sigma(z)");
    v("max_normal_angle_deg", max_normal_angle_deg, "region growing: cell vs region normal [deg]");
    v("max_plane_distance", max_plane_distance, "growing/refinement: plane distance < this * sigma(z)");
    v("min_region_cells", min_region_cells, "regions with fewer cells are dropped");
    v("max_incidence_deg", max_incidence_deg,
      "planes seen more obliquely (normal to view ray) are veils, not described [deg]");
    v("merge_angle_deg", merge_angle_deg, "coplanar merge: normal angle [deg]");
    v("merge_offset", merge_offset, "coplanar merge: plane offset [m]");
    v("merge_apart_min_cells", merge_apart_min_cells,
      "coplanar merge of regions that do not touch: both this big [cells]");
  }
};

struct PlaneRegion {
  // n . p + d = 0 in the cloud's frame, n unit and pointing towards the camera.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double rms = 0.0;                   // RMS distance of the inliers to the plane [m]
  std::vector<std::uint32_t> pixels;  // row-major pixel indices of the inliers
  // The inliers' principal variances (ascending) [m^2] and their direction of largest spread,
  // when `moments` (the segmenter and find_plates set them, from the sums they fit the plane from;
  // later stages then need not go over the pixels again).
  bool moments = false;
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();
  Eigen::Vector3d major = Eigen::Vector3d::UnitX();
  // Seen within a few degrees of edge-on (max_incidence_deg): the veil of mixed pixels a depth
  // sensor leaves between an edge and what lies behind it (they line the rays, so their "plane"
  // holds the view direction), or a surface too oblique to measure. It keeps its pixels from the
  // later stages (curved primitives, plates) as any plane does, but is no primitive.
  bool veil = false;
  // Formed by find_plates: an assembly of thin parts, which the description tries as a ring.
  bool plate = false;
};

// Plate-like assemblies of thin parts — a valve wheel's rim and spokes, a grating — which no
// plane cell and no cylinder fit because each part is only a few pixels wide: a connected set of
// the points left over (4-neighbours, depth steps below max_depth_step) whose least-squares plane
// they all lie near (RMS below max_rms) becomes one plane whose outer boundary spans the
// assembly; the hierarchy paper's perception sees a valve so, as one circular plane (its IV-C).
struct PlateParams {
  int min_pixels = 300;               // smaller leftovers are noise or object rims
  double max_rms = 0.012;             // [m]: a 3 cm tube's front lies within its radius of a plane
  double max_depth_step = 0.02;       // [m] between neighbouring pixels of one assembly
  double max_normal_view_deg = 70.0;  // plates seen more obliquely are left alone

  template <class Visitor>
  void visit(Visitor& v) {
    v("min_pixels", min_pixels, "an assembly needs at least this many points");
    v("max_rms", max_rms, "RMS distance to its plane at most [m]");
    v("max_depth_step", max_depth_step, "depth step between neighbouring pixels at most [m]");
    v("max_normal_view_deg", max_normal_view_deg, "angle between its normal and the view ray at most [deg]");
  }
};

struct PlaneSegmentation {
  std::vector<PlaneRegion> planes;
  // Per pixel: index into planes, or -1.
  std::vector<std::int32_t> labels;
  // Per pixel: its depth layer Lambda(z) (eq. 1), kNoLayer when unmeasured; computed once per
  // frame and shared with the later stages (Theta is |layer difference| <= 2).
  std::vector<std::int32_t> layers;
  // Pixel lists of planes an earlier frame had or a later stage removed, kept for the next
  // segmentation to fill (their capacity is what lets a steady stream allocate nothing).
  std::vector<std::vector<std::uint32_t>> spare_pixels;
  // An empty pixel list for a new plane: a spare one, with its capacity, when there is one.
  std::vector<std::uint32_t> take_spare_pixels() {
    std::vector<std::uint32_t> pixels;
    if (!spare_pixels.empty()) {
      pixels = std::move(spare_pixels.back());
      spare_pixels.pop_back();
      pixels.clear();
    }
    return pixels;
  }
};

namespace detail {
struct PlaneWorkspace;
}

// Keeps its working buffers from frame to frame (and `out`'s pixel lists): in steady state a
// frame allocates nothing. One segmenter per thread; a copy gets buffers of its own.
// Appends plates among the pixels with taken[i] != kTaken to planes.planes (normal towards the
// camera), their pixel lists from planes.spare_pixels where it has some. Pixels marked kVeil (a
// veil plane's) connect an assembly's parts and join a plate within max_rms of its plane; the
// plane is fitted to the free pixels (kFree). `buffers` are its working memory, kept by the
// caller from frame to frame.
constexpr std::uint8_t kFree = 0, kTaken = 1, kVeil = 2;
struct PlateBuffers {
  std::vector<std::int32_t> component;
  std::vector<std::uint32_t> stack, members;
};
void find_plates(const cloud::Cloud& cloud, const std::vector<std::uint8_t>& taken, const PlateParams& params,
                 PlaneSegmentation& planes, PlateBuffers& buffers);

class PlaneSegmenter {
 public:
  explicit PlaneSegmenter(const PlaneSegmentationParams& params = {}, const DepthModel& model = DepthModel());
  PlaneSegmenter(const PlaneSegmenter& other);
  PlaneSegmenter& operator=(const PlaneSegmenter& other);
  ~PlaneSegmenter();
  // Throws InvalidInput for an unorganized cloud. An empty or all-NaN cloud gives no planes.
  void segment(const cloud::Cloud& cloud, PlaneSegmentation& out) const;

 private:
  PlaneSegmentationParams params_;
  DepthModel model_;
  std::unique_ptr<detail::PlaneWorkspace> workspace_;
};

// Least-squares plane through points (PCA): normal, d, centroid, RMS. Needs >= 3 points.
PlaneRegion fit_plane(const std::vector<Eigen::Vector3d>& points);

}  // namespace afford::perception
