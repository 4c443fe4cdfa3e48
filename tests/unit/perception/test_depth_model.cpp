// The depth model (whole-body paper eqs. 1-3) and temporal fusion (eq. 4) on constructed data.
#include <gtest/gtest.h>

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/perception/depth_model.hpp"
#include "afford/perception/temporal_fusion.hpp"

using namespace afford::perception;

TEST(DepthModel, PaperParametersSpanNearToFar) {
  const DepthModel model;  // N = 315 mm, F = 9870 mm, L_max = 820
  EXPECT_EQ(model.layer(0.315), 0);
  EXPECT_EQ(model.layer(9.870), 820);
  EXPECT_NEAR(model.depth(0), 0.315, 1e-12);
  EXPECT_NEAR(model.depth(820), 9.870, 1e-9);
  EXPECT_EQ(model.max_layer(), 820);
  // Lambda is the inverse of Lambda^-1 on every layer, and monotone.
  for (std::int32_t i = 0; i <= 820; ++i) {
    ASSERT_EQ(model.layer(model.depth(i)), i);
    if (i > 0) {
      ASSERT_GT(model.depth(i), model.depth(i - 1));
    }
  }
}

TEST(DepthModel, NoMeasurementHasNoLayer) {
  const DepthModel model;
  EXPECT_EQ(model.layer(0.0), kNoLayer);
  EXPECT_EQ(model.layer(std::nan("")), kNoLayer);
  EXPECT_EQ(model.layer(-1.0), kNoLayer);
  EXPECT_EQ(model.layer(0.2), kNoLayer);   // nearer than N
  EXPECT_EQ(model.layer(12.0), kNoLayer);  // farther than F
  EXPECT_FALSE(model.adjacent(1.0, 0.0));
}

TEST(DepthModel, LayerRangeGrowsQuadraticallyWithDepth) {
  const DepthModel model;
  // Gamma(i) = Lambda^-1(i+1) - Lambda^-1(i-1) ~ 2 z^2 step (eq. 2).
  for (double z : {0.5, 1.0, 2.0, 4.0}) {
    const std::int32_t i = model.layer(z);
    const double zi = model.depth(i);
    EXPECT_NEAR(model.layer_range(i), 2.0 * zi * zi * model.inverse_depth_step(), 1e-3 * model.layer_range(i))
        << z;
  }
  EXPECT_GT(model.layer_range(model.layer(4.0)), 10 * model.layer_range(model.layer(1.0)));
}

TEST(DepthModel, AdjacencyAllowsTwoLayers) {
  const DepthModel model;
  const std::int32_t i = model.layer(1.5);
  EXPECT_TRUE(model.adjacent(model.depth(i), model.depth(i)));
  EXPECT_TRUE(model.adjacent(model.depth(i), model.depth(i + 2)));
  EXPECT_TRUE(model.adjacent(model.depth(i), model.depth(i - 2)));
  EXPECT_FALSE(model.adjacent(model.depth(i), model.depth(i + 3)));
}

TEST(DepthModel, FitRecoversTheLatticeFromRoundedDepths) {
  // A Kinect-like sensor: f b = 580 px * 0.075 m, 1/8 px steps -> step = 1 / 348 per metre,
  // depths written as integer millimetres.
  const double step = 1.0 / (580.0 * 0.075 * 8.0);
  const DepthModel truth = DepthModel::from_step(0.5, 4.0, step);
  std::vector<double> observed;
  for (std::int32_t i = 0; i <= truth.max_layer(); ++i)
    observed.push_back(std::round(truth.depth(i) * 1000.0) / 1000.0);
  const DepthModel fitted = DepthModel::fit(observed, 0.001, 0.5, 4.0);
  EXPECT_NEAR(fitted.inverse_depth_step(), step, 1e-3 * step);
  for (double z : observed) {
    const std::int32_t i = fitted.layer(z);
    ASSERT_NE(i, kNoLayer);
    // Half a millimetre of rounding, plus the fit's own phase error: the phase averages the
    // rounding errors (uniform, +-0.5 mm) of a few hundred values, ~0.03 mm; allow 0.05 mm.
    EXPECT_NEAR(fitted.depth(i), z, 0.0005 + 0.00005) << z;
  }
  EXPECT_THROW(DepthModel::fit({1.0, 2.0}, 0.001, 0.5, 4.0), afford::InvalidInput);
}

TEST(TemporalFusion, RejectsVanishingAndDeviatingPixels) {
  const DepthModel model;
  const std::int32_t i = model.layer(1.0);
  const float on = float(model.depth(i)), plus2 = float(model.depth(i + 2)),
              plus3 = float(model.depth(i + 3));
  const float nan = std::nanf("");
  // Pixels: steady, within two layers, three layers apart, flickering, never measured.
  const std::vector<float> a{on, on, on, on, nan};
  const std::vector<float> b{on, plus2, on, nan, nan};
  const std::vector<float> c{on, on, plus3, on, nan};
  FusionResult result;
  TemporalFusion(model).fuse({&a, &b, &c}, 5, 1, result);
  EXPECT_EQ(result.kept, 2u);
  EXPECT_EQ(result.rejected_deviation, 1u);
  EXPECT_EQ(result.rejected_vanished, 1u);
  EXPECT_EQ(result.never_measured, 1u);
  EXPECT_FLOAT_EQ(result.depth[0], on);
  EXPECT_NEAR(result.depth[1], (2.0 * on + plus2) / 3.0, 1e-6);
  EXPECT_TRUE(std::isnan(result.depth[2]));
  EXPECT_TRUE(std::isnan(result.depth[3]));
  const std::vector<float> wrong_size{on};
  EXPECT_THROW(TemporalFusion(model).fuse({&a, &wrong_size}, 5, 1, result), afford::InvalidInput);
  EXPECT_THROW(TemporalFusion(model).fuse({}, 5, 1, result), afford::InvalidInput);
}
