// Temporal fusion of n depth images (whole-body paper, II "Temporal fusion", eq. 4).
//
// Over frames t_1..t_n each pixel x has the layer deviation
//   Delta(x) = max_t Lambda(Psi_t(x)) - min_t Lambda(Psi_t(x)).
// Pixels with Delta >= 3 (more than two subsequent layers) are depth outliers; pixels missing in
// any frame are temporal outliers (flickering), since Lambda(0) := -infinity. The fused depth of
// the others is the mean of their n measurements.
#pragma once

#include <cstdint>
#include <vector>

#include "afford/perception/depth_model.hpp"

namespace afford::perception {

struct TemporalFusionParams {
  // The paper rejects Delta >= 3.
  std::int32_t max_layer_deviation = 2;

  template <class Visitor>
  void visit(Visitor& v) {
    v("max_layer_deviation", max_layer_deviation,
      "largest accepted layer deviation (paper: 2, i.e. reject >= 3)");
  }
};

struct FusionResult {
  std::uint32_t width = 0, height = 0;
  // Fused depth [m], NaN where rejected.
  std::vector<float> depth;
  std::size_t kept = 0;
  std::size_t rejected_vanished = 0;   // missing in at least one frame (but not in all)
  std::size_t rejected_deviation = 0;  // Delta >= max_layer_deviation + 1
  std::size_t never_measured = 0;      // missing in every frame
};

class TemporalFusion {
 public:
  TemporalFusion(const DepthModel& model, const TemporalFusionParams& params = {});

  // Fuses equally sized depth images (row-major, metres, NaN or <= 0 = no measurement) into
  // `out`, reusing its buffers. Throws InvalidInput when there are no frames or sizes differ.
  void fuse(const std::vector<const std::vector<float>*>& frames, std::uint32_t width, std::uint32_t height,
            FusionResult& out) const;

 private:
  DepthModel model_;
  TemporalFusionParams params_;
};

}  // namespace afford::perception
