#include "afford/reachability/map_render.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "afford/common/error.hpp"

namespace afford::reachability {
namespace {
// Which map axes run along the image's columns and rows (rows upwards) for a cut normal.
void plane_axes(char axis, int& column_axis, int& row_axis, int& normal_axis) {
  switch (axis) {
    case 'x':
      column_axis = 1;
      row_axis = 2;
      normal_axis = 0;
      break;
    case 'y':
      column_axis = 0;
      row_axis = 2;
      normal_axis = 1;
      break;
    case 'z':
      column_axis = 0;
      row_axis = 1;
      normal_axis = 2;
      break;
    default:
      throw InvalidInput(std::string("slice axis must be x, y or z, got '") + axis + "'");
  }
}
}  // namespace

std::vector<ProjectedVoxel> projected_voxels(const StabilityMap& map, double min_value) {
  std::vector<ProjectedVoxel> out;
  const auto& n = map.header().position_cells;
  for (int ix = 0; ix < n[0]; ++ix)
    for (int iy = 0; iy < n[1]; ++iy)
      for (int iz = 0; iz < n[2]; ++iz) {
        const Eigen::Vector3d c = map.voxel_center(ix, iy, iz);
        const double v = map.projected(c);
        if (v > min_value) out.push_back({c, v});
      }
  return out;
}

std::vector<double> slice_values(const StabilityMap& map, const SliceParams& slice, int& columns, int& rows) {
  int ca, ra, na;
  plane_axes(slice.axis, ca, ra, na);
  const MapHeader& h = map.header();
  columns = h.position_cells[ca];
  rows = h.position_cells[ra];
  const int layer = static_cast<int>(std::floor((slice.coordinate - h.min[na]) / h.position_resolution));
  require_input(layer >= 0 && layer < h.position_cells[na],
                "slice at " + std::string(1, slice.axis) + " = " + std::to_string(slice.coordinate) +
                    " m is outside the map [" + std::to_string(h.min[na]) + ", " +
                    std::to_string(h.max()[na]) + "]");
  std::vector<double> values(static_cast<std::size_t>(columns) * rows, -1.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      int index[3];
      index[ca] = c;
      index[ra] = rows - 1 - r;
      index[na] = layer;
      const Eigen::Vector3d center = map.voxel_center(index[0], index[1], index[2]);
      if (map.reachable(center)) values[static_cast<std::size_t>(r) * columns + c] = map.projected(center);
    }
  return values;
}

void write_slice_png(const StabilityMap& map, const SliceParams& slice, const SupportPolygon* polygon,
                     const std::string& path) {
  int columns = 0, rows = 0;
  const std::vector<double> values = slice_values(map, slice, columns, rows);
  const int s = std::max(1, slice.pixels_per_voxel);
  const int bar = 40, caption = 28;
  cv::Mat image(rows * s + caption, columns * s + bar, CV_8UC3, cv::Scalar(255, 255, 255));
  // The projected values are small (a few orientation bins of 405 are reached per voxel), so
  // colours span [0, the slice's maximum], which the caption states.
  double top = 0.0;
  for (double v : values) top = std::max(top, v);
  if (top <= 0.0) top = 1.0;
  cv::Mat gray(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) gray.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat lut;
  cv::applyColorMap(gray, lut, cv::COLORMAP_JET);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      const double v = values[static_cast<std::size_t>(r) * columns + c];
      const cv::Scalar colour =
          v < 0 ? cv::Scalar(60, 60, 60)
                : cv::Scalar(lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(255 * v / top))));
      cv::rectangle(image, cv::Rect(c * s, r * s, s, s), colour, cv::FILLED);
    }
  for (int i = 0; i < rows * s; ++i) {
    const int k = 255 - static_cast<int>(255.0 * i / std::max(1, rows * s - 1));
    cv::line(image, {columns * s + 8, i}, {columns * s + 24, i}, cv::Scalar(lut.at<cv::Vec3b>(0, k)));
  }
  int ca, ra, na;
  plane_axes(slice.axis, ca, ra, na);
  const MapHeader& h = map.header();
  const auto to_pixel = [&](double a, double b) {
    return cv::Point(static_cast<int>((a - h.min[ca]) / h.position_resolution * s),
                     static_cast<int>(rows * s - (b - h.min[ra]) / h.position_resolution * s));
  };
  if (polygon && !polygon->empty()) {
    if (slice.axis == 'z') {
      std::vector<cv::Point> pts;
      for (const auto& v : polygon->vertices()) pts.push_back(to_pixel(v.x(), v.y()));
      cv::polylines(image, pts, true, cv::Scalar(255, 255, 255), 2);
    }
    const Eigen::Vector2d c = polygon->center();
    const cv::Point p =
        slice.axis == 'z' ? to_pixel(c.x(), c.y()) : to_pixel(slice.axis == 'y' ? c.x() : c.y(), 0.0);
    cv::rectangle(image, cv::Rect(p.x - 4, p.y - 4, 8, 8), cv::Scalar(255, 0, 0), cv::FILLED);
  }
  const char names[3] = {'x', 'y', 'z'};
  char text[200];
  std::snprintf(text, sizeof(text), "%s %s, %c = %.2f m: %c [%.2f, %.2f], %c [%.2f, %.2f], max %.3f",
                h.end_effector.c_str(), "eq. 11", slice.axis, slice.coordinate, names[ca], h.min[ca],
                h.max()[ca], names[ra], h.min[ra], h.max()[ra], top);
  cv::putText(image, text, {4, rows * s + 19}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  require_input(cv::imwrite(path, image), "cannot write PNG '" + path + "'");
}

}  // namespace afford::reachability
