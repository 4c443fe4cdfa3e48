#include "afford/visualizer/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "canvas.hpp"

namespace afford::visualizer {
namespace {

using Eigen::Vector3d;

constexpr int kTitleHeight = 32;  // a panel's caption [px]

bool wanted(const RenderParams& params, const DrawnAffordance& a) {
  if (!(a.certainty >= params.min_certainty)) return false;
  return params.labels.empty() ||
         std::find(params.labels.begin(), params.labels.end(), a.label) != params.labels.end();
}

// With a spacing, one affordance per label and cube of that side (for a pair: per pair of cubes),
// the most certain: a dense sampling of a large plane then shows as an even grid of poses.
std::vector<std::size_t> thinned(const std::vector<DrawnAffordance>& affordances,
                                 std::vector<std::size_t> order, double spacing) {
  if (!(spacing > 0)) return order;
  using Cell = std::array<long long, 6>;
  auto cell_of = [spacing](const Vector3d& p, long long* out) {
    for (int k = 0; k < 3; ++k) out[k] = (long long)std::floor(p[k] / spacing);
  };
  std::map<std::pair<std::string, Cell>, std::size_t> best;
  for (const std::size_t i : order) {
    const DrawnAffordance& a = affordances[i];
    Cell cell{};
    cell_of(a.e1.translation(), cell.data());
    if (a.e2) cell_of(a.e2->translation(), cell.data() + 3);
    auto [it, inserted] = best.try_emplace({a.label, cell}, i);
    if (!inserted && a.certainty > affordances[it->second].certainty) it->second = i;
  }
  order.clear();
  for (const auto& [cell, i] : best) order.push_back(i);
  return order;
}

// One picture of the camera's view: the affordances `order` and then the paths. The ends of the
// affordances' lines within the picture are added to `ends`.
std::size_t draw_view(detail::CameraView& view, const std::vector<DrawnAffordance>& affordances,
                      const std::vector<std::size_t>& order, const RenderParams& params,
                      const std::vector<DrawnPath>& paths, std::vector<cv::Point>& ends) {
  cv::Mat& image = view.panel().image;
  const cv::Rect whole(0, 0, image.cols, image.rows);
  auto project = [&](const Vector3d& p_W, cv::Point& out) {
    if (!view.project(p_W, out)) return false;
    if (whole.contains(out)) ends.push_back(out);
    return true;
  };
  std::size_t drawn = 0;
  const int thickness = std::max(1, int(std::lround(view.scale() * 0.75)));
  for (const std::size_t i : order) {
    const DrawnAffordance& a = affordances[i];
    double r, g, b;
    certainty_colour(a.certainty, r, g, b);
    const cv::Scalar colour(255 * b, 255 * g, 255 * r);
    bool any = false;
    for (const auto* e : {&a.e1, a.e2 ? &*a.e2 : nullptr}) {
      if (e == nullptr) continue;
      const auto [from, to] = pose_line(*e, params.line_length);
      cv::Point p0, p1;
      if (project(from, p0) && project(to, p1))
        cv::line(image, p0, p1, colour, thickness, cv::LINE_AA), any = true;
    }
    cv::Point q0, q1;
    if (a.e2 && project(a.e1.translation(), q0) && project(a.e2->translation(), q1)) {
      cv::line(image, q0, q1, colour, std::max(1, thickness / 2), cv::LINE_AA);
    }
    drawn += any;
  }
  for (const auto& path_W : paths) {
    const cv::Scalar colour(path_W.color & 0xFF, (path_W.color >> 8) & 0xFF, (path_W.color >> 16) & 0xFF);
    cv::Point previous;
    bool have_previous = false;
    for (const auto& p : path_W.points) {
      cv::Point q;
      const bool visible = view.project(p, q);
      if (visible && have_previous) cv::line(image, previous, q, colour, thickness + 1, cv::LINE_AA);
      if (visible && &p == &path_W.points.back())
        cv::circle(image, q, 3 * thickness, colour, cv::FILLED, cv::LINE_AA);
      previous = q;
      have_previous = visible;
    }
  }
  return drawn;
}

}  // namespace

std::vector<std::size_t> drawing_order(const std::vector<DrawnAffordance>& affordances,
                                       const RenderParams& params) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < affordances.size(); ++i) {
    if (wanted(params, affordances[i])) order.push_back(i);
  }
  order = thinned(affordances, std::move(order), params.spacing);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return affordances[a].certainty != affordances[b].certainty
               ? affordances[a].certainty < affordances[b].certainty
               : a < b;
  });
  return order;
}

void certainty_colour(double c, double& r, double& g, double& b) {
  c = std::clamp(std::isfinite(c) ? c : 0.0, 0.0, 1.0);
  r = 1.0 - c, g = c, b = 0.0;
}

namespace {

// The panels: one of everything, or one per label (those asked for, else those present), each
// with its caption.
struct Panels {
  std::vector<std::vector<std::size_t>> order;
  std::vector<std::string> titles;
};
Panels panels_of(const std::vector<DrawnAffordance>& affordances, const std::vector<std::size_t>& order,
                 const RenderParams& params) {
  Panels out;
  if (!params.panels) {
    out.order.push_back(order);
    return out;
  }
  std::vector<std::string> labels = params.labels;
  if (labels.empty()) {
    for (const std::size_t i : order) labels.push_back(affordances[i].label);
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  }
  for (const auto& label : labels) {
    auto& panel = out.order.emplace_back();
    for (const std::size_t i : order) {
      if (affordances[i].label == label) panel.push_back(i);
    }
    out.titles.push_back(label + ": " + std::to_string(panel.size()) +
                         (params.spacing > 0 ? " shown" : " poses"));
  }
  if (out.order.empty()) out.order.emplace_back(), out.titles.push_back("no affordances");
  return out;
}

// The part of a w x h view around the lines' ends: the 2nd to 98th percentile of them each way
// (so a few strays do not widen it), with a margin of a third of its size (at least 40 pixels),
// at the view's aspect ratio.
cv::Rect part_around(const std::vector<cv::Point>& ends, int w, int h) {
  std::vector<int> xs, ys;
  for (const auto& p : ends) xs.push_back(p.x), ys.push_back(p.y);
  const auto percentile = [](std::vector<int>& v, double q) {
    const auto at = v.begin() + std::ptrdiff_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), at, v.end());
    return *at;
  };
  const cv::Point lo(percentile(xs, 0.02), percentile(ys, 0.02)),
      hi(percentile(xs, 0.98), percentile(ys, 0.98));
  const cv::Rect area(lo, hi + cv::Point(1, 1));
  const int margin = std::max(40, std::max(area.width, area.height) / 3);
  cv::Rect grown(area.x - margin, area.y - margin, area.width + 2 * margin, area.height + 2 * margin);
  if (grown.width * h < grown.height * w) {
    const int wide = (grown.height * w + h - 1) / h;
    grown.x -= (wide - grown.width) / 2, grown.width = wide;
  } else {
    const int tall = (grown.width * h + w - 1) / w;
    grown.y -= (tall - grown.height) / 2, grown.height = tall;
  }
  grown.width = std::min(grown.width, w), grown.height = std::min(grown.height, h);
  grown.x = std::clamp(grown.x, 0, w - grown.width), grown.y = std::clamp(grown.y, 0, h - grown.height);
  return grown;
}

}  // namespace

std::size_t render_png(const cloud::Cloud& cloud_C, const geometry::Pose3& X_WC,
                       const std::vector<DrawnAffordance>& affordances, const RenderParams& params,
                       const std::string& path, const std::vector<DrawnPath>& paths) {
  const Panels panels = panels_of(affordances, drawing_order(affordances, params), params);
  const int n = int(panels.order.size());
  const double s = std::max(1.0, params.scale);
  const int w = int(cloud_C.points.width * s), h = int(cloud_C.points.height * s);
  cv::Mat views(h, w * n, CV_8UC3);
  cv::Mat key(views.size(), CV_32F);
  std::size_t drawn = 0;
  std::vector<cv::Point> ends;  // of the lines drawn, in a panel's pixels, over all panels
  for (int k = 0; k < n; ++k) {
    const cv::Rect rect(k * w, 0, w, h);
    // CameraView fits the intrinsics, and throws for a cloud that is not organized.
    detail::CameraView view(cloud_C, X_WC, s, {views(rect), key(rect)});
    drawn += draw_view(view, affordances, panels.order[std::size_t(k)], params, paths, ends);
  }
  // Each panel's part shown: all of it, or the same part around what was drawn in any of them.
  const cv::Rect shown = params.crop && !ends.empty() ? part_around(ends, w, h) : cv::Rect(0, 0, w, h);
  const int title = params.panels ? kTitleHeight : 0;
  cv::Mat image(title + shown.height, shown.width * n, CV_8UC3);
  for (int k = 0; k < n; ++k) {
    views(shown + cv::Point(k * w, 0))
        .copyTo(image(cv::Rect(k * shown.width, title, shown.width, shown.height)));
    if (params.panels) {
      cv::Mat bar = image(cv::Rect(k * shown.width, 0, shown.width, title));
      detail::draw_title(bar, panels.titles[std::size_t(k)], title);
    }
  }
  detail::write_png(image, path);
  return drawn;
}

}  // namespace afford::visualizer
