#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"

namespace afford::visualizer::detail {
namespace {

using Eigen::Vector3d;

constexpr float kEmpty = -std::numeric_limits<float>::infinity();
// What touches a surface shows: a surface counts as this much farther (camera) or lower
// (overhead) than it is, the depth noise of an RGB-D camera at a few metres.
constexpr double kSurfaceTolerance = 0.02;

cv::Vec3b faded(const cloud::Cloud& c, const pcl::PointXYZRGBA& p, double brightness) {
  const double r = c.has_color ? p.r : 128, g = c.has_color ? p.g : 128, b = c.has_color ? p.b : 128;
  auto mix = [&](double v) { return cv::saturate_cast<uchar>(brightness * (0.45 * v + 0.55 * 200)); };
  return cv::Vec3b(mix(b), mix(g), mix(r));
}

}  // namespace

cv::Scalar bgr(std::uint32_t rgb) { return cv::Scalar(rgb & 0xFF, (rgb >> 8) & 0xFF, (rgb >> 16) & 0xFF); }

void write_png(const cv::Mat& image, const std::string& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception& e) {
    throw InvalidInput(path + ": cannot write the PNG: " + e.what());
  }
  if (!ok) throw InvalidInput(path + ": cannot write the PNG");
}

CameraView::CameraView(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC, double scale, Panel panel)
    : k_(cloud::fit_intrinsics(cloud_C)),
      s_(std::max(1.0, scale)),
      X_WC_(X_WC),
      X_CW_(X_WC.inverse()),
      panel_(std::move(panel)) {
  panel_.image.setTo(cv::Scalar(255, 255, 255));
  panel_.key.setTo(cv::Scalar(kEmpty));
  const int w = int(cloud_C.points.width), h = int(cloud_C.points.height);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud_C.points[std::size_t(v) * w + u];
      if (!std::isfinite(p.z) || !(p.z > 0)) continue;
      const cv::Vec3b colour = faded(cloud_C, p, 1.0);
      const cv::Rect cell(int(u * s_), int(v * s_), std::max(1, int((u + 1) * s_) - int(u * s_)),
                          std::max(1, int((v + 1) * s_) - int(v * s_)));
      const cv::Rect inside = cell & cv::Rect(0, 0, panel_.image.cols, panel_.image.rows);
      panel_.image(inside).setTo(cv::Scalar(colour[0], colour[1], colour[2]));
      panel_.key(inside).setTo(cv::Scalar(1.0 / (p.z + kSurfaceTolerance)));
    }
  }
}

bool CameraView::project(const Vector3d& p_W, Vector3d& pixel, double near) const {
  const Vector3d p = X_CW_ * p_W;
  if (!(p.z() > near)) return false;
  // Cloud pixel u covers [u s, (u + 1) s) of the panel; its centre is (u + 0.5) s - 0.5.
  pixel = Vector3d((k_.fx * p.x() / p.z() + k_.cx + 0.5) * s_ - 0.5,
                   (k_.fy * p.y() / p.z() + k_.cy + 0.5) * s_ - 0.5, 1.0 / p.z());
  return std::abs(pixel.x()) < 1e6 && std::abs(pixel.y()) < 1e6;
}

bool CameraView::project(const Vector3d& p_W, cv::Point& pixel) const {
  Vector3d q;
  if (!project(p_W, q)) return false;
  pixel = cv::Point(int(std::lround(q.x())), int(std::lround(q.y())));
  return true;
}

OverheadView::OverheadView(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                           const std::vector<Vector3d>& extra, Panel panel)
    : panel_(std::move(panel)) {
  panel_.image.setTo(cv::Scalar(250, 250, 250));
  panel_.key.setTo(cv::Scalar(kEmpty));
  const Eigen::Isometry3d T = X_WC.isometry();
  std::vector<Vector3d> points_W;
  points_W.reserve(cloud_C.points.size() / 4);
  std::vector<const pcl::PointXYZRGBA*> source;
  source.reserve(points_W.capacity());
  for (const auto& p : cloud_C.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    points_W.push_back(T * Vector3d(p.x, p.y, p.z));
    source.push_back(&p);
  }
  // The region: the bulk of the points (outliers dropped), the extra points, a margin.
  auto percentile = [&](int axis, double q) {
    if (points_W.empty()) return 0.0;
    std::vector<double> v;
    v.reserve(points_W.size() / 8 + 1);
    for (std::size_t i = 0; i < points_W.size(); i += 8) v.push_back(points_W[i][axis]);
    const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size())));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
  };
  double lo[2] = {percentile(0, 0.02), percentile(1, 0.02)},
         hi[2] = {percentile(0, 0.98), percentile(1, 0.98)};
  if (points_W.empty()) lo[0] = lo[1] = std::numeric_limits<double>::max(), hi[0] = hi[1] = -lo[0];
  for (const auto& e : extra) {
    for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], e[a]), hi[a] = std::max(hi[a], e[a]);
  }
  if (!(lo[0] <= hi[0]) || !(lo[1] <= hi[1])) lo[0] = lo[1] = -1, hi[0] = hi[1] = 1;
  const double margin = 0.25;
  const double span_x = hi[0] - lo[0] + 2 * margin, span_y = hi[1] - lo[1] + 2 * margin;
  m_ = std::max(span_x / panel_.image.cols, span_y / panel_.image.rows);
  centre_ = Eigen::Vector2d(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
  // The points, higher over lower, brighter the higher they are.
  double z_lo = percentile(2, 0.02), z_hi = percentile(2, 0.98);
  if (!(z_hi > z_lo)) z_hi = z_lo + 1.0;
  const int size = std::max(1, int(std::ceil(0.01 / m_)));  // a point covers about 1 cm
  for (std::size_t i = 0; i < points_W.size(); ++i) {
    cv::Point q;
    if (!project(points_W[i], q)) continue;
    const float key = float(points_W[i].z() - kSurfaceTolerance);
    const cv::Rect cell = cv::Rect(q.x - size / 2, q.y - size / 2, size, size) &
                          cv::Rect(0, 0, panel_.image.cols, panel_.image.rows);
    if (cell.empty() || panel_.key.at<float>(q.y, q.x) >= key) continue;
    const double brightness = 0.6 + 0.4 * std::clamp((points_W[i].z() - z_lo) / (z_hi - z_lo), 0.0, 1.0);
    const cv::Vec3b colour = faded(cloud_C, *source[i], brightness);
    panel_.image(cell).setTo(cv::Scalar(colour[0], colour[1], colour[2]));
    panel_.key(cell).setTo(cv::Scalar(key));
  }
}

bool OverheadView::project(const Vector3d& p_W, Vector3d& pixel) const {
  pixel = Vector3d(0.5 * panel_.image.cols + (p_W.x() - centre_.x()) / m_ - 0.5,
                   0.5 * panel_.image.rows - (p_W.y() - centre_.y()) / m_ - 0.5, p_W.z());
  return pixel.x() > -1e6 && pixel.x() < 1e6 && pixel.y() > -1e6 && pixel.y() < 1e6;
}

bool OverheadView::project(const Vector3d& p_W, cv::Point& pixel) const {
  Vector3d q;
  if (!project(p_W, q)) return false;
  pixel = cv::Point(int(std::lround(q.x())), int(std::lround(q.y())));
  return pixel.x >= 0 && pixel.y >= 0 && pixel.x < panel_.image.cols && pixel.y < panel_.image.rows;
}

std::vector<Triangle> robot_triangles(const robot::RobotModel& model, const Eigen::Isometry3d& X_WR,
                                      const Eigen::VectorXd& q) {
  robot::LinkPoses X_RL;
  model.forward_kinematics(q, X_RL);
  std::vector<Triangle> out;
  auto add = [&](const Eigen::Isometry3d& X_WS, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
    out.push_back({X_WS * a, X_WS * b, X_WS * c});
  };
  constexpr int kSegments = 16;
  constexpr double kPi = 3.14159265358979323846;
  for (std::size_t i = 0; i < model.num_links(); ++i) {
    for (const auto& shape : model.links()[i].shapes) {
      const Eigen::Isometry3d X_WS = X_WR * X_RL[i] * shape.X_LS;
      const Vector3d d = shape.dimensions;
      if (shape.type == robot::CollisionShape::Type::Box) {
        const Vector3d h = 0.5 * d;
        auto corner = [&](int k) {
          return Vector3d(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z());
        };
        // The six faces, two triangles each (corner bits: x = 1, y = 2, z = 4).
        static const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                        {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
        for (const auto& f : faces) {
          add(X_WS, corner(f[0]), corner(f[1]), corner(f[2]));
          add(X_WS, corner(f[0]), corner(f[2]), corner(f[3]));
        }
      } else if (shape.type == robot::CollisionShape::Type::Cylinder) {
        const double r = d.x(), h = 0.5 * d.y();
        for (int k = 0; k < kSegments; ++k) {
          const double a0 = 2 * kPi * k / kSegments, a1 = 2 * kPi * (k + 1) / kSegments;
          const Vector3d p0(r * std::cos(a0), r * std::sin(a0), 0), p1(r * std::cos(a1), r * std::sin(a1), 0);
          const Vector3d up(0, 0, h);
          add(X_WS, p0 - up, p1 - up, p1 + up);
          add(X_WS, p0 - up, p1 + up, p0 + up);
          add(X_WS, -up, p0 - up, p1 - up);
          add(X_WS, up, p0 + up, p1 + up);
        }
      } else {
        const double r = d.x();
        constexpr int kRings = 8;
        auto at = [&](int ring, int k) {
          const double polar = kPi * ring / kRings, azimuth = 2 * kPi * k / kSegments;
          return Vector3d(r * std::sin(polar) * std::cos(azimuth), r * std::sin(polar) * std::sin(azimuth),
                          r * std::cos(polar));
        };
        for (int ring = 0; ring < kRings; ++ring) {
          for (int k = 0; k < kSegments; ++k) {
            add(X_WS, at(ring, k), at(ring + 1, k), at(ring + 1, k + 1));
            add(X_WS, at(ring, k), at(ring + 1, k + 1), at(ring, k + 1));
          }
        }
      }
    }
  }
  return out;
}

std::size_t fill_triangle(Panel& panel, const Vector3d& a, const Vector3d& b, const Vector3d& c,
                          const cv::Scalar& colour, double alpha, bool write_key) {
  const int w = panel.image.cols, h = panel.image.rows;
  const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()})))),
            x1 = std::min(w - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()})))),
            y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()})))),
            y1 = std::min(h - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
  const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (x0 > x1 || y0 > y1 || std::abs(area) < 1e-9) return 0;
  std::size_t drawn = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      // Barycentric weights of the pixel centre.
      const double wa = ((b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y)) / area;
      const double wb = ((c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y)) / area;
      const double wc = 1.0 - wa - wb;
      if (wa < 0 || wb < 0 || wc < 0) continue;
      const float key = float(wa * a.z() + wb * b.z() + wc * c.z());
      float& buffer = panel.key.at<float>(y, x);
      if (!(key > buffer)) continue;
      cv::Vec3b& pixel = panel.image.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k)
        pixel[k] = cv::saturate_cast<uchar>(alpha * colour[k] + (1.0 - alpha) * pixel[k]);
      if (write_key) buffer = key;
      ++drawn;
    }
  }
  return drawn;
}

void put_text(cv::Mat& image, const std::string& text, cv::Point origin, double size,
              const cv::Scalar& colour) {
  const int thickness = std::max(1, int(std::lround(size * 1.6)));
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(255, 255, 255), thickness + 3,
              cv::LINE_AA);
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, size, colour, thickness, cv::LINE_AA);
}

void draw_title(cv::Mat& image, const std::string& title, int height) {
  image(cv::Rect(0, 0, image.cols, height)).setTo(cv::Scalar(60, 45, 35));
  // As large as fits the width, down to a size still readable (then cut).
  double size = 0.65;
  int baseline = 0;
  while (size > 0.4 &&
         cv::getTextSize(title, cv::FONT_HERSHEY_SIMPLEX, size, 1, &baseline).width > image.cols - 20) {
    size -= 0.05;
  }
  cv::putText(image, title, cv::Point(10, height - 11), cv::FONT_HERSHEY_SIMPLEX, size,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

namespace {
constexpr double kLegendText = 0.45;
constexpr int kLegendRow = 22, kLegendMark = 26;

int entry_width(const LegendEntry& e) {
  int baseline = 0;
  return kLegendMark + 8 +
         cv::getTextSize(e.text, cv::FONT_HERSHEY_SIMPLEX, kLegendText, 1, &baseline).width + 18;
}
}  // namespace

int legend_height(const std::vector<LegendEntry>& entries, int width) {
  int rows = entries.empty() ? 0 : 1, x = 10;
  for (const auto& e : entries) {
    const int ew = entry_width(e);
    if (x + ew > width && x > 10) ++rows, x = 10;
    x += ew;
  }
  return rows * kLegendRow + 10;
}

void draw_legend(cv::Mat& image, const std::vector<LegendEntry>& entries, int height) {
  const int top = image.rows - height;
  image(cv::Rect(0, top, image.cols, height)).setTo(cv::Scalar(245, 245, 245));
  int x = 10, y = top + kLegendRow - 6;
  for (const auto& e : entries) {
    const int ew = entry_width(e);
    if (x + ew > image.cols && x > 10) x = 10, y += kLegendRow;
    const cv::Point mid(x + kLegendMark / 2, y - 5);
    switch (e.mark) {
      case LegendEntry::Mark::Line:
        cv::line(image, cv::Point(x, y - 5), cv::Point(x + kLegendMark, y - 5), e.colour, 3, cv::LINE_AA);
        break;
      case LegendEntry::Mark::Disc:
        cv::circle(image, mid, 7, e.colour, cv::FILLED, cv::LINE_AA);
        break;
      case LegendEntry::Mark::Ring:
        cv::circle(image, mid, 7, e.colour, 2, cv::LINE_AA);
        break;
      case LegendEntry::Mark::Box:
        cv::rectangle(image, cv::Point(x + 4, y - 13), cv::Point(x + kLegendMark - 4, y + 2), e.colour,
                      cv::FILLED);
        break;
    }
    cv::putText(image, e.text, cv::Point(x + kLegendMark + 8, y), cv::FONT_HERSHEY_SIMPLEX, kLegendText,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    x += ew;
  }
}

}  // namespace afford::visualizer::detail
