#include "afford/perception/plane_segmentation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "afford/common/error.hpp"
#include "grid.hpp"
#include "point_sums.hpp"

namespace afford::perception {
namespace {

using Sums = detail::PointSums;

// The widest normal angle growing and merging allow, however uncertain the normals.
constexpr double kMaxGrowAngle = 30.0 * M_PI / 180.0;

struct Cell {
  Sums sums;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double d = 0.0, rms = 0.0, z = 0.0;
  double flatness = 0.0;  // rms / sigma(z): seeds are taken flattest first
  // The standard deviation of its normal's direction [rad]: sqrt(lambda_0 / (n lambda_1)) from
  // its points' principal variances (a slope fitted to n points spread by lambda_1 along it,
  // scattered by lambda_0 across). 1-2 degrees at 1 m, 7 at 2.6 m (8-pixel cells).
  double normal_sigma = 0.0;
  bool planar = false;
  std::int32_t region = -1;
  bool tried = false;
};

bool finite_point(const pcl::PointXYZRGBA& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

void set_moments(const Sums& sums, PlaneRegion& plane) {
  const auto eig = sums.principal();
  plane.variances = eig.eigenvalues();
  plane.major = eig.eigenvectors().col(2);
  plane.moments = true;
}

}  // namespace

PlaneRegion fit_plane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3)
    throw InvalidInput("fit_plane: " + std::to_string(points.size()) + " points; need 3");
  Sums s;
  for (const auto& p : points) s.add(p.x(), p.y(), p.z());
  PlaneRegion r;
  double mse = 0;
  s.fit_plane(r.normal, r.d, mse);
  r.centroid = s.centroid();
  r.rms = std::sqrt(mse);
  return r;
}

namespace detail {

// The segmenter's buffers, kept from frame to frame: a frame like the last allocates nothing.
struct PlaneWorkspace {
  struct Region {
    Sums sums;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double d = 0.0;
    std::uint32_t begin = 0, end = 0;  // its cells: grown[begin, end), in the order they joined
  };
  std::vector<Cell> cells;
  std::vector<std::uint32_t> order;  // planar cells, flattest first
  std::vector<std::uint32_t> grown;  // the regions' cells, region after region
  std::vector<Region> regions, merged;
  std::vector<std::int32_t> parent, region_of_cell, merged_index, cell_owner;
  std::vector<std::uint8_t> touching;                     // regions x regions: touching on the cell grid
  std::vector<std::uint32_t> merged_cells, merged_begin;  // each merged region's cells, flat
  std::vector<std::array<std::int32_t, 4>> ring;
  std::vector<int> cell_of_column, cell_of_row;
  std::vector<std::uint32_t> seeds;
  detail::PixelFifo frontier;
  std::vector<std::uint8_t> full;  // per cell: every measured pixel labelled by the seeding
  std::vector<Sums> sums;
};

}  // namespace detail

PlaneSegmenter::PlaneSegmenter(const PlaneSegmentationParams& params, const DepthModel& model)
    : params_(params), model_(model), workspace_(std::make_unique<detail::PlaneWorkspace>()) {
  if (params.cell_size < 2) throw InvalidInput("plane segmentation: cell_size must be >= 2");
  if (!(params.sigma_1m > 0.0)) throw InvalidInput("plane segmentation: sigma_1m must be positive");
}

PlaneSegmenter::PlaneSegmenter(const PlaneSegmenter& other)
    : params_(other.params_), model_(other.model_), workspace_(std::make_unique<detail::PlaneWorkspace>()) {}

PlaneSegmenter& PlaneSegmenter::operator=(const PlaneSegmenter& other) {
  params_ = other.params_;
  model_ = other.model_;
  return *this;
}

PlaneSegmenter::~PlaneSegmenter() = default;

namespace {

// One frame's segmentation: the stages of PlaneSegmenter::segment over the frame's cloud, in the
// segmenter's kept buffers.
class SegmentationFrame {
 public:
  using Region = detail::PlaneWorkspace::Region;
  SegmentationFrame(const cloud::Cloud& cloud, const PlaneSegmentationParams& params, const DepthModel& model,
                    detail::PlaneWorkspace& ws, PlaneSegmentation& out)
      : pts(cloud.points),
        width(int(cloud.points.width)),
        height(int(cloud.points.height)),
        cs(params.cell_size),
        cells_x(width / cs),
        cells_y(height / cs),
        params_(params),
        model_(model),
        ws(ws),
        out(out),
        layer(out.layers) {}

  void sum_cells();      // 1. cells: running sums, continuity, planarity; the layers
  void grow_regions();   // 2. regions grown on the cell grid from the flattest cells
  void merge_regions();  // 3. coplanar regions merged
  bool pass_growing_test(const Region& a, const Region& b) const;  // touching pieces, far away
  void index_owners();  // 4. pixels: which regions own and surround each cell,
  void seed_pixels();   //    the region cells' pixels within the plane band,
  void flood_pixels();  //    a flood outwards from them
  void fit_planes();    // 5. the planes from their pixels

 private:
  static constexpr std::int32_t kCrowded = -2;  // a cell surrounded by more than four regions
  double sigma(double z) const { return params_.sigma_1m * z * z; }
  bool depth_continuous(int cx, int cy) const;
  int broken_lines(int cx, int cy, int along, int across) const;
  bool one_cell_thin(const Region& region) const;
  void find_touching(std::size_t R);
  bool near_region(std::uint32_t pixel, std::int32_t r) const;

  const pcl::PointCloud<pcl::PointXYZRGBA>& pts;
  const int width, height, cs, cells_x, cells_y;
  const PlaneSegmentationParams& params_;
  const DepthModel& model_;
  detail::PlaneWorkspace& ws;
  PlaneSegmentation& out;
  std::vector<std::int32_t>& layer;
  std::vector<Cell>& cells = ws.cells;
  std::vector<std::uint32_t>& order = ws.order;
  std::vector<std::uint32_t>& grown = ws.grown;
  std::vector<Region>& regions = ws.regions;
  std::vector<Region>& merged = ws.merged;
  std::vector<std::int32_t>& parent = ws.parent;
  std::vector<std::int32_t>& region_of_cell = ws.region_of_cell;
  std::vector<std::int32_t>& merged_index = ws.merged_index;
  std::vector<std::int32_t>& cell_owner = ws.cell_owner;
  std::vector<std::uint8_t>& touching = ws.touching;
  std::vector<std::uint32_t>& merged_cells = ws.merged_cells;
  std::vector<std::array<std::int32_t, 4>>& ring = ws.ring;
  std::vector<int>& cell_of_column = ws.cell_of_column;
  std::vector<int>& cell_of_row = ws.cell_of_row;
  std::vector<std::uint32_t>& seeds = ws.seeds;
  detail::PixelFifo& frontier = ws.frontier;
  std::vector<std::uint8_t>& full = ws.full;
  std::vector<Sums>& sums = ws.sums;
};

void SegmentationFrame::sum_cells() {
  // The layers of the pixels beyond the last full cell of a row or column; the cells' own are
  // computed as the cells are summed.
  for (int v = 0; v < height; ++v) {
    for (int u = v < cells_y * cs ? cells_x * cs : 0; u < width; ++u) {
      const std::size_t i = std::size_t(v) * width + u;
      layer[i] = model_.layer(pts[i].z);
    }
  }
  cells.assign(std::size_t(cells_x) * cells_y, Cell{});
  const double min_valid = params_.min_valid_fraction * cs * cs;
  for (int cy = 0; cy < cells_y; ++cy) {
    for (int cx = 0; cx < cells_x; ++cx) {
      Cell& cell = cells[std::size_t(cy) * cells_x + cx];
      for (int v = cy * cs; v < (cy + 1) * cs; ++v) {
        for (int u = cx * cs; u < (cx + 1) * cs; ++u) {
          const std::size_t i = std::size_t(v) * width + u;
          const auto& p = pts[i];
          layer[i] = model_.layer(p.z);
          if (finite_point(p)) cell.sums.add(p.x, p.y, p.z);
        }
      }
      if (cell.sums.n < min_valid) continue;
      if (!depth_continuous(cx, cy)) continue;
      // The plane fit of PointSums::fit_plane, from the one eigen-decomposition that also gives
      // the in-plane spread for the normal's uncertainty.
      const auto principal = cell.sums.principal();
      const Eigen::Vector3d centroid = cell.sums.centroid();
      cell.normal = principal.eigenvectors().col(0);
      if (cell.normal.dot(centroid) > 0.0) cell.normal = -cell.normal;
      cell.d = -cell.normal.dot(centroid);
      const double mse = std::max(0.0, principal.eigenvalues()(0));
      cell.rms = std::sqrt(mse);
      cell.z = cell.sums.sz / cell.sums.n;
      cell.flatness = cell.rms / sigma(cell.z);
      cell.normal_sigma = std::sqrt(Sums::normal_variance(principal.eigenvalues(), cell.sums.n));
      cell.planar = cell.rms < params_.cell_planarity * sigma(cell.z) + 1e-4;
    }
  }
}

// A depth discontinuity across the cell rules it out: a jump between neighbours of more than 2
// layers (Theta, eq. 3) beyond the line's own gradient (the median step), in at least half its
// rows or half its columns. Measuring against the gradient keeps steep faces: seen at 75 degrees
// neighbours on one plane are 2-3 layers apart everywhere, which plain Theta would call a
// discontinuity at every pixel; an occluding edge is one large jump. Columns as well as rows:
// a cell cut by an edge running along its rows (a rim's top in front of a wall) holds two
// parallel strips of points at different depths, which a plane tilted between them fits
// exactly, so only the steps across the edge show it.
bool SegmentationFrame::depth_continuous(int cx, int cy) const {
  return 2 * broken_lines(cx, cy, 1, width) < cs && 2 * broken_lines(cx, cy, width, 1) < cs;
}

// The lines of the cell (rows when `along` is 1, columns when it is the width) in which some
// step to the next pixel along them is more than 2 layers off the line's median step.
int SegmentationFrame::broken_lines(int cx, int cy, int along, int across) const {
  const std::size_t first = std::size_t(cy * cs) * std::size_t(width) + std::size_t(cx * cs);
  int broken = 0;
  for (int line = 0; line < cs; ++line) {
    int steps[64];
    int count = 0;
    const std::size_t start = first + std::size_t(line) * std::size_t(across);
    for (int k = 0; k + 1 < cs; ++k) {
      const std::size_t i0 = start + std::size_t(k) * std::size_t(along), i1 = i0 + std::size_t(along);
      if (!std::isfinite(pts[i0].z) || !std::isfinite(pts[i1].z)) continue;
      const std::int32_t l0 = layer[i0], l1 = layer[i1];
      if (l0 == kNoLayer || l1 == kNoLayer) continue;
      if (count < 64) steps[count++] = l1 - l0;
    }
    if (count == 0) continue;
    // Steps within 2 of each other are within 2 of their median: the common case, a smooth line.
    int lo = steps[0], hi = steps[0];
    for (int k = 1; k < count; ++k) lo = std::min(lo, steps[k]), hi = std::max(hi, steps[k]);
    if (hi - lo <= 2) continue;
    // The median step, by insertion sort: a line has cell_size - 1 steps.
    int sorted[64];
    for (int k = 0; k < count; ++k) {
      int j = k;
      while (j > 0 && sorted[j - 1] > steps[k]) sorted[j] = sorted[j - 1], --j;
      sorted[j] = steps[k];
    }
    const int median = sorted[count / 2];
    for (int k = 0; k < count; ++k) {
      if (std::abs(steps[k] - median) > 2) {
        ++broken;
        break;
      }
    }
  }
  return broken;
}

void SegmentationFrame::grow_regions() {
  order.clear();
  for (std::uint32_t i = 0; i < cells.size(); ++i) {
    if (cells[i].planar) order.push_back(i);
  }
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return cells[a].flatness < cells[b].flatness; });
  const double max_angle = params_.max_normal_angle_deg * M_PI / 180.0, cos_grow = std::cos(max_angle);
  regions.clear();
  grown.clear();
  for (std::uint32_t seed : order) {
    if (cells[seed].region >= 0 || cells[seed].tried) continue;
    detail::PlaneWorkspace::Region region{cells[seed].sums, cells[seed].normal, cells[seed].d,
                                          std::uint32_t(grown.size()), 0};
    const auto id = static_cast<std::int32_t>(regions.size());
    cells[seed].region = id;
    grown.push_back(seed);
    double refit_at = 2.0 * region.sums.n;
    // Breadth first: the region's cells, in the order they joined, are the queue.
    for (std::size_t head = region.begin; head < grown.size(); ++head) {
      const std::uint32_t c = grown[head];
      const int cx = int(c % cells_x), cy = int(c / cells_x);
      const int nx[] = {cx + 1, cx - 1, cx, cx}, ny[] = {cy, cy, cy + 1, cy - 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= cells_x || ny[k] >= cells_y) continue;
        const std::uint32_t nb = std::uint32_t(ny[k]) * cells_x + nx[k];
        Cell& cell = cells[nb];
        if (!cell.planar || cell.region >= 0) continue;
        // The angle allowed: max_normal_angle_deg, or three times the cell's own normal's
        // uncertainty when that is larger (far away), up to 30 degrees.
        const double allowed = std::min(std::max(max_angle, 3.0 * cell.normal_sigma), kMaxGrowAngle);
        if (cell.normal.dot(region.normal) < (allowed > max_angle ? std::cos(allowed) : cos_grow)) continue;
        const Eigen::Vector3d c_nb = cell.sums.centroid();
        if (std::abs(region.normal.dot(c_nb) + region.d) > params_.max_plane_distance * sigma(cell.z))
          continue;
        cell.region = id;
        region.sums.add(cell.sums);
        grown.push_back(nb);
        if (region.sums.n > refit_at) {  // refit as the region doubles: O(log n) eigenproblems
          double mse;
          region.sums.fit_plane(region.normal, region.d, mse);
          refit_at = 2.0 * region.sums.n;
        }
      }
    }
    region.end = std::uint32_t(grown.size());
    // A region one cell thin is the crease between two faces (cells straddling the edge fit an
    // in-between plane within the noise), not a surface.
    const bool thin = one_cell_thin(region);
    if (int(region.end - region.begin) < params_.min_region_cells || thin) {
      for (std::uint32_t j = region.begin; j < region.end; ++j) {
        cells[grown[j]].region = -1;
        cells[grown[j]].tried = true;  // not a seed again; may still join a larger region
      }
      grown.resize(region.begin);
      continue;
    }
    double mse;
    region.sums.fit_plane(region.normal, region.d, mse);
    regions.push_back(region);
  }
}

bool SegmentationFrame::one_cell_thin(const Region& region) const {
  double mx = 0, my = 0, mxx = 0, myy = 0, mxy = 0;
  for (std::uint32_t k = region.begin; k < region.end; ++k) {
    const std::uint32_t c = grown[k];
    const double x = double(c % cells_x), y = double(c / cells_x);
    mx += x;
    my += y;
    mxx += x * x;
    myy += y * y;
    mxy += x * y;
  }
  const double k = double(region.end - region.begin);
  mx /= k;
  my /= k;
  const double a = mxx / k - mx * mx, b = mxy / k - mx * my, e = myy / k - my * my;
  const double minor_variance = 0.5 * (a + e) - std::sqrt(0.25 * (a - e) * (a - e) + b * b);
  return minor_variance < 0.1;  // a line of cells, one wide
}

// Far away, depth noise (sigma_1m z^2: 1 cm at 2.6 m) and the sensor's depth steps tilt and
// shift the planes of a wall's small pieces by more than merge_angle_deg and merge_offset. Two
// touching pieces are one surface when each passes the test a cell passes to join the other
// while growing: normals within max_normal_angle_deg (or three times their uncertainty, up to
// kMaxGrowAngle) and each centroid within max_plane_distance sigma(z) of the other's plane. Near
// the camera that is stricter than merge_offset (6 mm at 1 m), so a box's top beside the table
// stays apart.
bool SegmentationFrame::pass_growing_test(const Region& a, const Region& b) const {
  // The normals' own uncertainty widens the angle allowed for small pieces far away, as it does
  // for cells.
  const auto normal_variance = [](const Sums& sums) {
    return Sums::normal_variance(sums.principal().eigenvalues(), sums.n);
  };
  const double allowed =
      std::min(std::max(params_.max_normal_angle_deg * M_PI / 180.0,
                        3.0 * std::sqrt(normal_variance(a.sums) + normal_variance(b.sums))),
               kMaxGrowAngle);
  if (a.normal.dot(b.normal) < std::cos(allowed)) return false;
  const Eigen::Vector3d ca = a.sums.centroid(), cb = b.sums.centroid();
  return std::abs(a.normal.dot(cb) + a.d) <= params_.max_plane_distance * sigma(cb.z()) &&
         std::abs(b.normal.dot(ca) + b.d) <= params_.max_plane_distance * sigma(ca.z());
}

void SegmentationFrame::merge_regions() {
  const double cos_merge = std::cos(params_.merge_angle_deg * M_PI / 180.0);
  const std::size_t R = regions.size();
  parent.resize(R);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  find_touching(R);
  for (std::size_t i = 0; i < R; ++i) {
    for (std::size_t j = i + 1; j < R; ++j) {
      // Apart on the image, only large pieces merge (a table seen around the objects on it);
      // two boxes' tops at the same height stay two.
      const bool apart = !touching[i * R + j];
      if (regions[i].normal.dot(regions[j].normal) < cos_merge) {
        if (!apart && pass_growing_test(regions[i], regions[j]))
          parent[root(std::int32_t(j))] = root(std::int32_t(i));
        continue;
      }
      const std::size_t cells_i = regions[i].end - regions[i].begin,
                        cells_j = regions[j].end - regions[j].begin;
      if (apart && std::min(cells_i, cells_j) < std::size_t(params_.merge_apart_min_cells)) continue;
      const Eigen::Vector3d ci = regions[i].sums.centroid(), cj = regions[j].sums.centroid();
      const bool offsets_agree = std::abs(regions[i].normal.dot(cj) + regions[i].d) <= params_.merge_offset &&
                                 std::abs(regions[j].normal.dot(ci) + regions[j].d) <= params_.merge_offset;
      if (!offsets_agree && !(!apart && pass_growing_test(regions[i], regions[j]))) continue;
      parent[root(std::int32_t(j))] = root(std::int32_t(i));
    }
  }
  // Merged regions in the order of their first part; each one's cells are its parts' cells, part
  // after part.
  merged_index.assign(R, -1);
  merged.clear();
  for (std::size_t i = 0; i < R; ++i) {
    const std::int32_t r = root(std::int32_t(i));
    if (merged_index[r] < 0) {
      merged_index[r] = std::int32_t(merged.size());
      merged.push_back(detail::PlaneWorkspace::Region{});
    }
    auto& m = merged[merged_index[r]];
    m.sums.add(regions[i].sums);
    m.end += regions[i].end - regions[i].begin;  // its cell count, for now
  }
  std::uint32_t offset = 0;
  for (auto& m : merged) {
    const std::uint32_t count = m.end;
    m.begin = m.end = offset;
    offset += count;
    double mse;
    m.sums.fit_plane(m.normal, m.d, mse);
  }
  merged_cells.resize(offset);
  for (std::size_t i = 0; i < R; ++i) {
    auto& m = merged[merged_index[root(std::int32_t(i))]];
    for (std::uint32_t k = regions[i].begin; k < regions[i].end; ++k) merged_cells[m.end++] = grown[k];
  }
}

void SegmentationFrame::find_touching(std::size_t R) {
  // Regions touching on the cell grid (8-neighbourhood).
  region_of_cell.assign(cells.size(), -1);
  for (std::size_t r = 0; r < R; ++r) {
    for (std::uint32_t k = regions[r].begin; k < regions[r].end; ++k)
      region_of_cell[grown[k]] = std::int32_t(r);
  }
  touching.assign(R * R, 0);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::int32_t a = region_of_cell[c];
    if (a < 0) continue;
    const int cx = int(c % cells_x), cy = int(c / cells_x);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= cells_x || y >= cells_y) continue;
        const std::int32_t b = region_of_cell[std::size_t(y) * cells_x + x];
        if (b >= 0 && b != a) touching[std::size_t(std::min(a, b)) * R + std::size_t(std::max(a, b))] = 1;
      }
    }
  }
}

void SegmentationFrame::index_owners() {
  cell_owner.assign(cells.size(), -1);
  for (std::size_t r = 0; r < merged.size(); ++r) {
    for (std::uint32_t k = merged[r].begin; k < merged[r].end; ++k)
      cell_owner[merged_cells[k]] = std::int32_t(r);
  }
  // The regions owning a cell or one of its 8 neighbours, up to four (kCrowded: more), and the
  // cell of each image column and row: the flood asks for every pixel it tests.
  ring.resize(cells.size());
  for (int cy = 0; cy < cells_y; ++cy) {
    for (int cx = 0; cx < cells_x; ++cx) {
      std::array<std::int32_t, 4>& owners = ring[std::size_t(cy) * cells_x + cx];
      owners.fill(-1);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= cells_x || y >= cells_y) continue;
          const std::int32_t r = cell_owner[std::size_t(y) * cells_x + x];
          if (r < 0 || owners[3] == kCrowded) continue;
          int k = 0;
          while (k < 4 && owners[k] >= 0 && owners[k] != r) ++k;
          if (k == 4) {
            owners[3] = kCrowded;
          } else {
            owners[k] = r;
          }
        }
      }
    }
  }
  cell_of_column.resize(std::size_t(width));
  cell_of_row.resize(std::size_t(height));
  for (int u = 0; u < width; ++u) cell_of_column[u] = std::min(u / cs, cells_x - 1);
  for (int v = 0; v < height; ++v) cell_of_row[v] = std::min(v / cs, cells_y - 1);
}

bool SegmentationFrame::near_region(std::uint32_t pixel, std::int32_t r) const {
  const int cx = cell_of_column[pixel % std::uint32_t(width)], cy = cell_of_row[pixel / std::uint32_t(width)];
  const std::array<std::int32_t, 4>& owners = ring[std::size_t(cy) * cells_x + cx];
  if (owners[3] != kCrowded) return owners[0] == r || owners[1] == r || owners[2] == r || owners[3] == r;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= cells_x || y >= cells_y) continue;
      if (cell_owner[std::size_t(y) * cells_x + x] == r) return true;
    }
  }
  return false;
}

void SegmentationFrame::seed_pixels() {
  seeds.clear();
  full.assign(cells.size(), 0);
  for (std::size_t r = 0; r < merged.size(); ++r) {
    for (std::uint32_t k = merged[r].begin; k < merged[r].end; ++k) {
      const std::uint32_t c = merged_cells[k];
      const int cx = int(c % cells_x), cy = int(c / cells_x);
      double labelled = 0.0;
      for (int v = cy * cs; v < (cy + 1) * cs; ++v) {
        for (int u = cx * cs; u < (cx + 1) * cs; ++u) {
          const std::uint32_t i = std::uint32_t(v) * width + u;
          const auto& p = pts[i];
          if (!finite_point(p)) continue;
          const double dist = std::abs(merged[r].normal.dot(Eigen::Vector3d(p.x, p.y, p.z)) + merged[r].d);
          if (dist <= params_.max_plane_distance * sigma(p.z)) {
            out.labels[i] = std::int32_t(r);
            seeds.push_back(i);
            labelled += 1.0;
          }
        }
      }
      // Labels are only ever set: such a cell's pixels stay its region's, and its running sums
      // are theirs.
      full[c] = labelled == cells[c].sums.n;
    }
  }
}

void SegmentationFrame::flood_pixels() {
  // The flood starts from the labelled pixels with an unlabelled neighbour, in the order labelled:
  // the others can take nothing (labels are only ever set), so leaving them out changes no label.
  frontier.clear();
  for (const std::uint32_t i : seeds) {
    const int u = int(i % std::uint32_t(width)), v = int(i / std::uint32_t(width));
    if ((u + 1 < width && out.labels[i + 1] < 0) || (u > 0 && out.labels[i - 1] < 0) ||
        (v + 1 < height && out.labels[i + std::uint32_t(width)] < 0) ||
        (v > 0 && out.labels[i - std::uint32_t(width)] < 0)) {
      frontier.push_back(i);
    }
  }
  detail::flood4(
      frontier, width, height,
      [&](std::uint32_t i, std::uint32_t j) {
        if (out.labels[j] >= 0) return false;
        const std::int32_t r = out.labels[i];
        const auto& q = pts[j];
        if (!finite_point(q) || !near_region(j, r)) return false;
        // Theta relative to the plane: the layer step between i and j may exceed 2 by what the
        // plane itself predicts between their rays (steep faces), not more.
        const Eigen::Vector3d qj(q.x, q.y, q.z);
        if (!detail::theta(layer, i, j)) {
          const Eigen::Vector3d& n = merged[r].normal;
          const Eigen::Vector3d ray_i(pts[i].x / pts[i].z, pts[i].y / pts[i].z, 1.0),
              ray_j = qj / double(q.z);
          const double zi = -merged[r].d / n.dot(ray_i), zj = -merged[r].d / n.dot(ray_j);
          const std::int32_t li = layer[i], lj = layer[j];
          const std::int32_t pi = model_.layer(zi), pj = model_.layer(zj);
          if (li == kNoLayer || lj == kNoLayer || pi == kNoLayer || pj == kNoLayer) return false;
          if (std::abs((lj - li) - (pj - pi)) > 2) return false;
        }
        return std::abs(merged[r].normal.dot(qj) + merged[r].d) <= params_.max_plane_distance * sigma(q.z);
      },
      [&](std::uint32_t i, std::uint32_t j) { out.labels[j] = out.labels[i]; });
}

void SegmentationFrame::fit_planes() {
  const double cos_edge_on = std::cos(params_.max_incidence_deg * M_PI / 180.0);
  sums.assign(merged.size(), Sums{});
  out.planes.resize(merged.size());
  for (auto& plane : out.planes) plane.pixels = out.take_spare_pixels();
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (full[c]) sums[cell_owner[c]].add(cells[c].sums);
  }
  const int covered_w = cells_x * cs, covered_h = cells_y * cs;
  for (int v = 0; v < height; ++v) {
    const std::uint32_t row = std::uint32_t(v) * std::uint32_t(width);
    const std::size_t cell_row = std::size_t(cell_of_row[v]) * std::size_t(cells_x);
    const bool row_in_cells = v < covered_h;
    for (int u = 0; u < width; ++u) {
      const std::uint32_t i = row + std::uint32_t(u);
      const std::int32_t r = out.labels[i];
      if (r < 0) continue;
      out.planes[r].pixels.push_back(i);
      if (row_in_cells && u < covered_w && full[cell_row + std::size_t(cell_of_column[u])]) continue;
      sums[r].add(pts[i].x, pts[i].y, pts[i].z);
    }
  }
  for (std::size_t r = 0; r < merged.size(); ++r) {
    PlaneRegion& plane = out.planes[r];
    double mse = 0;
    sums[r].fit_plane(plane.normal, plane.d, mse);
    plane.centroid = sums[r].centroid();
    plane.rms = std::sqrt(mse);
    set_moments(sums[r], plane);
    plane.veil = std::abs(plane.normal.dot(plane.centroid.normalized())) < cos_edge_on;
  }
}

}  // namespace

void PlaneSegmenter::segment(const cloud::Cloud& cloud, PlaneSegmentation& out) const {
  const auto& pts = cloud.points;
  const int width = static_cast<int>(pts.width), height = static_cast<int>(pts.height);
  if (std::size_t(width) * std::size_t(height) != pts.size() || (height <= 1 && !pts.empty())) {
    throw InvalidInput("plane segmentation needs an organized cloud; got " + std::to_string(width) + "x" +
                       std::to_string(height) + " with " + std::to_string(pts.size()) + " points");
  }
  // The planes' pixel lists go back to the pool, to be refilled.
  for (auto& plane : out.planes) {
    if (plane.pixels.capacity() > 0) out.spare_pixels.push_back(std::move(plane.pixels));
  }
  out.planes.clear();
  out.labels.assign(pts.size(), -1);
  out.layers.resize(pts.size());
  if (pts.empty()) return;
  SegmentationFrame frame(cloud, params_, model_, *workspace_, out);
  frame.sum_cells();
  frame.grow_regions();
  frame.merge_regions();
  frame.index_owners();
  frame.seed_pixels();
  frame.flood_pixels();
  frame.fit_planes();
}

namespace {

// The connected, depth-continuous component of free pixels at `seed` (numbered `id` in
// buffers.component) into buffers.members.
void flood_free_component(const cloud::Cloud& cloud, const std::vector<std::uint8_t>& taken,
                          const PlateParams& params, std::size_t seed, std::int32_t id,
                          PlateBuffers& buffers) {
  const auto& pts = cloud.points;
  const int w = int(pts.width), h = int(pts.height);
  auto& component = buffers.component;
  const auto free_at = [&](std::size_t i) {
    return taken[i] != kTaken && std::isfinite(pts[i].z) && component[i] < 0;
  };
  buffers.members.clear();
  buffers.stack.assign(1, std::uint32_t(seed));
  component[seed] = id;
  while (!buffers.stack.empty()) {
    const std::uint32_t i = buffers.stack.back();
    buffers.stack.pop_back();
    buffers.members.push_back(i);
    const int u = int(i % std::uint32_t(w)), v = int(i / std::uint32_t(w));
    const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int x = u + du[k], y = v + dv[k];
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      const std::size_t j = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (!free_at(j) || std::abs(pts[j].z - pts[i].z) > params.max_depth_step) continue;
      component[j] = id;
      buffers.stack.push_back(std::uint32_t(j));
    }
  }
}

// The plate of one component: a plane fitted to the assembly's own points; veil points (mixed
// pixels along its silhouette, which connect its parts across the gaps a veil plane cut) join it
// where they lie on that plane, and are left where they drift towards what lies behind. A few of
// its own points may stand off the plane (a valve's stem, seen at a slant behind its hub, runs
// back to the wall): the points within twice max_rms of the plane are refitted, up to three
// times, and the rest left out, when they are at most a tenth. False when it is no plate.
bool fit_plate(const cloud::Cloud& cloud, const std::vector<std::uint8_t>& taken, const PlateParams& params,
               std::vector<std::uint32_t>& members, detail::PointSums& sums, Eigen::Vector3d& n, double& d,
               double& mse) {
  const auto& pts = cloud.points;
  std::size_t own = 0;
  for (auto i : members) {
    if (taken[i] == kVeil) continue;
    sums.add(pts[i].x, pts[i].y, pts[i].z);
    ++own;
  }
  if (int(own) < params.min_pixels) return false;
  sums.fit_plane(n, d, mse);
  const auto distance = [&](std::uint32_t i) {
    return std::abs(n.dot(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z)) + d);
  };
  std::size_t kept = own;
  for (int round = 0; round < 3 && !(std::sqrt(mse) <= params.max_rms); ++round) {
    detail::PointSums near;
    for (auto i : members) {
      if (taken[i] != kVeil && distance(i) <= 2.0 * params.max_rms) near.add(pts[i].x, pts[i].y, pts[i].z);
    }
    if (near.n < 0.9 * double(own) || near.n < 3) break;
    kept = std::size_t(near.n);
    sums = near;
    sums.fit_plane(n, d, mse);
  }
  if (!(std::sqrt(mse) <= params.max_rms)) return false;
  if (kept < own) {
    members.erase(std::remove_if(members.begin(), members.end(),
                                 [&](std::uint32_t i) {
                                   return taken[i] != kVeil && !(distance(i) <= 2.0 * params.max_rms);
                                 }),
                  members.end());
  }
  if (kept < members.size()) {
    const auto off_plane = [&](std::uint32_t i) {
      return taken[i] == kVeil && !(distance(i) <= params.max_rms);
    };
    members.erase(std::remove_if(members.begin(), members.end(), off_plane), members.end());
    sums = detail::PointSums{};
    for (auto i : members) sums.add(pts[i].x, pts[i].y, pts[i].z);
    sums.fit_plane(n, d, mse);
  }
  return true;
}

}  // namespace

void find_plates(const cloud::Cloud& cloud, const std::vector<std::uint8_t>& taken, const PlateParams& params,
                 PlaneSegmentation& planes, PlateBuffers& buffers) {
  const auto& pts = cloud.points;
  buffers.component.assign(pts.size(), -1);
  std::int32_t next = 0;
  for (std::size_t seed = 0; seed < pts.size(); ++seed) {
    if (taken[seed] == kTaken || !std::isfinite(pts[seed].z) || buffers.component[seed] >= 0) continue;
    flood_free_component(cloud, taken, params, seed, next++, buffers);
    detail::PointSums sums;
    Eigen::Vector3d n;
    double d = 0.0, mse = 0.0;
    if (!fit_plate(cloud, taken, params, buffers.members, sums, n, d, mse)) continue;
    const Eigen::Vector3d c = sums.centroid();
    if (n.dot(c) > 0.0) n = -n, d = -d;  // towards the camera
    if (std::acos(std::clamp(-n.dot(c.normalized()), -1.0, 1.0)) > params.max_normal_view_deg * M_PI / 180.0)
      continue;
    PlaneRegion r;
    r.normal = n;
    r.d = d;
    r.centroid = c;
    r.rms = std::sqrt(mse);
    r.plate = true;
    set_moments(sums, r);
    r.pixels = planes.take_spare_pixels();
    r.pixels.assign(buffers.members.begin(), buffers.members.end());
    std::sort(r.pixels.begin(), r.pixels.end());
    planes.planes.push_back(std::move(r));
  }
}

}  // namespace afford::perception
