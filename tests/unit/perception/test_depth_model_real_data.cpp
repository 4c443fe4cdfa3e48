// The depth model on real Kinect v1 depth images: the three consecutive PCL grabber frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "afford/perception/depth_model.hpp"
#include "afford/perception/temporal_fusion.hpp"
#include "test_support.hpp"

using namespace afford::perception;
namespace fs = std::filesystem;

namespace {

fs::path grabber_dir() { return afford::test::data_dir() / "pcl" / "grabber_sequences" / "tiff"; }

// The three depth images in metres (the TIFFs hold integer millimetres; 0 = no measurement).
std::vector<std::vector<float>> load_frames(int& width, int& height) {
  std::vector<std::vector<float>> frames;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(grabber_dir())) {
    if (e.path().filename().string().find("_depth.tiff") != std::string::npos) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const cv::Mat raw = cv::imread(f.string(), cv::IMREAD_ANYDEPTH);
    width = raw.cols;
    height = raw.rows;
    std::vector<float> z(std::size_t(raw.rows) * raw.cols);
    for (int v = 0; v < raw.rows; ++v) {
      for (int u = 0; u < raw.cols; ++u)
        z[std::size_t(v) * raw.cols + u] = raw.at<std::uint16_t>(v, u) * 0.001f;
    }
    frames.push_back(std::move(z));
  }
  return frames;
}

// The distinct depths of `frames`, in whole millimetres as the driver wrote them.
std::set<int> distinct_millimetres(const std::vector<std::vector<float>>& frames) {
  std::set<int> mm;
  for (const auto& f : frames) {
    for (float z : f) {
      if (z > 0) mm.insert(int(std::lround(z * 1000.0f)));
    }
  }
  return mm;
}

// The depth model fitted to those depths; this OpenNI driver truncates to millimetres.
DepthModel fit_to(const std::set<int>& distinct_mm) {
  std::vector<double> depths;
  for (int mm : distinct_mm) depths.push_back(mm / 1000.0);
  return DepthModel::fit(depths, 0.001, 0.315, 9.870, DepthModel::Quantization::Truncate);
}

#define REQUIRE_GRABBER_DATA()                                                                     \
  if (!fs::exists(grabber_dir())) {                                                                \
    GTEST_SKIP() << "real data not found at " << grabber_dir() << " (set AFFORD_DATA_DIR to run)"; \
  }

}  // namespace

TEST(DepthModelRealData, DistinctKinectDepthsFallOnTheFittedLayers) {
  REQUIRE_GRABBER_DATA();
  int w = 0, h = 0;
  const auto frames = load_frames(w, h);
  ASSERT_EQ(frames.size(), 3u);
  const std::set<int> distinct_mm = distinct_millimetres(frames);
  const DepthModel model = fit_to(distinct_mm);
  // The fitted step is the Kinect's: 1 / (f b * 8 sub-pixel steps) with f ~ 580 px, b ~ 7.5 cm.
  const double fb8 = 1.0 / model.inverse_depth_step();
  EXPECT_NEAR(fb8, 580.0 * 0.075 * 8.0, 0.05 * 580.0 * 0.075 * 8.0);
  // Every distinct value is the millimetre truncation of a layer: the layer lies in [mm, mm + 1),
  // give or take the fit's phase error (0.05 mm, see DepthModel.FitRecoversTheLatticeFromRoundedDepths).
  // (With rounding instead, the nearest values miss their layers by up to 0.6 mm: the OpenNI
  // driver of these frames truncates.)
  std::size_t on_layer = 0;
  for (int mm : distinct_mm) {
    const double layer_depth_mm = model.depth(model.layer((mm + 0.5) / 1000.0)) * 1000.0;
    const bool ok = layer_depth_mm >= mm - 0.05 && layer_depth_mm < mm + 1.05;
    on_layer += ok;
    if (!ok) ADD_FAILURE() << mm << " mm: nearest layer at " << layer_depth_mm << " mm";
  }
  EXPECT_EQ(on_layer, distinct_mm.size()) << distinct_mm.size() << " distinct depths";
  // The layers do not predict much that never occurs: the scene spans these depths densely, so
  // nearly every layer between the nearest and farthest value is seen. (Integers between layers
  // never are: the model says which millimetre values the driver cannot write.)
  const double z_min = *distinct_mm.begin() / 1000.0, z_max = *distinct_mm.rbegin() / 1000.0;
  const std::int32_t layers = model.layer(z_max) - model.layer(z_min) + 1;
  EXPECT_GT(double(distinct_mm.size()) / double(layers), 0.95) << layers << " layers";
  EXPECT_LE(distinct_mm.size(), std::size_t(layers));
  EXPECT_LT(double(layers), 0.5 * (*distinct_mm.rbegin() - *distinct_mm.begin()));
  // Fig. 3 of the whole-body paper: the layer range reaches 2 mm at 605 mm.
  EXPECT_NEAR(model.layer_range(model.layer(0.605)), 0.002, 0.0004);
}

TEST(DepthModelRealData, TemporalFusionOfThreeConsecutiveFrames) {
  REQUIRE_GRABBER_DATA();
  int w = 0, h = 0;
  const auto frames = load_frames(w, h);
  ASSERT_EQ(frames.size(), 3u);
  const DepthModel model = fit_to(distinct_millimetres({frames[0]}));
  const TemporalFusion fusion(model);
  const std::size_t total = std::size_t(w) * h;
  FusionResult result;
  // One frame three times: a perfectly still scene keeps every measured pixel.
  fusion.fuse({&frames[0], &frames[0], &frames[0]}, w, h, result);
  EXPECT_EQ(result.kept + result.never_measured, total);
  EXPECT_EQ(result.rejected_deviation + result.rejected_vanished, 0u);
  // The three real frames were taken 0.25 s apart by a moving camera (median per-pixel change
  // 3 mm between the first two, 8 mm between the last two: 1.5 to 4 layers at 0.85 m), so eq. 4
  // rejects much more over the second pair than over the first, and every pixel it keeps moved by
  // at most two layers.
  FusionResult first_pair, second_pair;
  fusion.fuse({&frames[0], &frames[1]}, w, h, first_pair);
  fusion.fuse({&frames[1], &frames[2]}, w, h, second_pair);
  EXPECT_GT(first_pair.kept, second_pair.kept + total / 10);
  EXPECT_GT(first_pair.rejected_vanished, 0u);  // flicker at edges and on dark surfaces
  for (std::size_t i = 0; i < total; ++i) {
    if (!std::isfinite(first_pair.depth[i])) continue;
    const double a = frames[0][i] + 0.0005, b = frames[1][i] + 0.0005;  // truncation centres
    // Two layers apart at most, plus half a layer of assignment on each side.
    const std::int32_t near_layer = model.layer(std::min(a, b));
    ASSERT_LE(std::abs(a - b), model.depth(near_layer + 3) - model.depth(near_layer) + 1e-6) << i;
  }
  fusion.fuse({&frames[0], &frames[1], &frames[2]}, w, h, result);
  EXPECT_EQ(result.kept + result.rejected_vanished + result.rejected_deviation + result.never_measured,
            total);
  EXPECT_LT(result.kept, second_pair.kept);
  // Fused depths lie within the range of their three measurements.
  for (std::size_t i = 0; i < total; ++i) {
    if (!std::isfinite(result.depth[i])) continue;
    const float lo = std::min({frames[0][i], frames[1][i], frames[2][i]});
    const float hi = std::max({frames[0][i], frames[1][i], frames[2][i]});
    ASSERT_GE(result.depth[i], lo - 1e-6f);
    ASSERT_LE(result.depth[i], hi + 1e-6f);
  }
  std::printf(
      "temporal fusion of the grabber frames: pair 1 kept %zu, pair 2 kept %zu; all three: kept %zu, "
      "vanished %zu, deviation %zu, never measured %zu (of %zu)\n",
      first_pair.kept, second_pair.kept, result.kept, result.rejected_vanished, result.rejected_deviation,
      result.never_measured, total);
}
