// The drawing pieces the pictures share (OpenCV stays in src/): the camera's view of an
// organized cloud with a depth buffer, a triangle rasterizer with a depth test, the robot's
// collision shapes as triangles, and text. Internal to the visualizer.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/robot/robot_model.hpp"
#include "afford/visualizer/render.hpp"

namespace afford::visualizer::detail {

cv::Scalar bgr(std::uint32_t rgb);

// Throws InvalidInput naming the file when it cannot be written.
void write_png(const cv::Mat& image, const std::string& path);

// A picture region with a "nearness" buffer: a pixel drawn with a larger key hides one with a
// smaller. The camera view's key is 1/z (linear in screen space, so interpolation over a
// triangle is exact); the overhead view's is the height.
struct Panel {
  cv::Mat image;  // CV_8UC3, a view into the whole picture
  cv::Mat key;    // CV_32F, -inf where nothing is drawn
};

// The cloud's points seen from its camera, faded so what is drawn on them stands out; each
// point's key is that of a surface 2 cm behind it, so what touches a surface shows.
class CameraView {
 public:
  CameraView(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC, double scale, Panel panel);
  // Sub-pixel position (x, y) in the panel and key (1/z) of a world point; false behind the
  // near plane (`near` metres in front of the camera).
  bool project(const Eigen::Vector3d& p_W, Eigen::Vector3d& pixel, double near = 0.05) const;
  bool project(const Eigen::Vector3d& p_W, cv::Point& pixel) const;
  Panel& panel() { return panel_; }
  double scale() const { return s_; }
  const domain::CameraIntrinsics& intrinsics() const { return k_; }
  // The camera's viewing direction in the world (its z axis).
  Eigen::Vector3d forward_W() const { return X_WC_.rotation_matrix().col(2); }

 private:
  domain::CameraIntrinsics k_;
  double s_ = 1.0;
  geometry::Pose3 X_WC_, X_CW_;
  Panel panel_;
};

// World x to the right, y up, seen from above: the cloud's points shaded by height.
class OverheadView {
 public:
  // The region shown: the cloud's points (2nd to 98th percentile) and `extra` points, with a margin.
  OverheadView(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
               const std::vector<Eigen::Vector3d>& extra, Panel panel);
  bool project(const Eigen::Vector3d& p_W, Eigen::Vector3d& pixel) const;
  bool project(const Eigen::Vector3d& p_W, cv::Point& pixel) const;
  Panel& panel() { return panel_; }
  double metres_per_pixel() const { return m_; }
  const Eigen::Vector2d& centre() const { return centre_; }

 private:
  Panel panel_;
  double m_ = 0.01;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
};

struct Triangle {
  Eigen::Vector3d a, b, c;  // world frame
};

// The robot's collision shapes (boxes, cylinders, spheres) at configuration q, root at X_WR.
std::vector<Triangle> robot_triangles(const robot::RobotModel& model, const Eigen::Isometry3d& X_WR,
                                      const Eigen::VectorXd& q);

// Fills the triangle whose vertices are (x, y, key) in `panel`: where its key beats the
// buffer's, the pixel takes `colour` blended by `alpha`; the buffer is updated when
// `write_key`. Returns the number of pixels drawn.
std::size_t fill_triangle(Panel& panel, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, const cv::Scalar& colour, double alpha, bool write_key);

// Draws the robot's triangles in a view, flat-shaded by the angle to `light_W`. Returns the
// pixels drawn.
template <class View>
std::size_t draw_robot(View& view, const std::vector<Triangle>& triangles, const Eigen::Vector3d& light_W,
                       const cv::Scalar& colour, double alpha, bool write_key) {
  std::size_t drawn = 0;
  for (const Triangle& t : triangles) {
    Eigen::Vector3d a, b, c;
    if (!view.project(t.a, a) || !view.project(t.b, b) || !view.project(t.c, c)) continue;
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    const double norm = n.norm();
    if (!(norm > 0)) continue;
    const double shade = 0.45 + 0.55 * std::abs(n.dot(light_W)) / norm;
    drawn += fill_triangle(view.panel(), a, b, c, colour * shade, alpha, write_key);
  }
  return drawn;
}

// Text with a white halo, readable over any background.
void put_text(cv::Mat& image, const std::string& text, cv::Point origin, double size,
              const cv::Scalar& colour);

// A title bar across the top of `image` (its first `height` rows).
void draw_title(cv::Mat& image, const std::string& title, int height);

struct LegendEntry {
  std::string text;
  cv::Scalar colour;
  enum class Mark { Line, Disc, Ring, Box } mark = Mark::Line;
};
// A legend in rows along the bottom `height` rows of `image`.
void draw_legend(cv::Mat& image, const std::vector<LegendEntry>& entries, int height);
// The height a legend of these entries needs in a picture `width` pixels wide.
int legend_height(const std::vector<LegendEntry>& entries, int width);

}  // namespace afford::visualizer::detail
