#include "afford/perception/temporal_fusion.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "afford/common/error.hpp"

namespace afford::perception {

TemporalFusion::TemporalFusion(const DepthModel& model, const TemporalFusionParams& params)
    : model_(model), params_(params) {
  if (params.max_layer_deviation < 0) {
    throw InvalidInput("temporal fusion: max_layer_deviation = " +
                       std::to_string(params.max_layer_deviation) + " must be >= 0");
  }
}

void TemporalFusion::fuse(const std::vector<const std::vector<float>*>& frames, std::uint32_t width,
                          std::uint32_t height, FusionResult& out) const {
  if (frames.empty()) throw InvalidInput("temporal fusion: no frames");
  const std::size_t n = std::size_t(width) * height;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f] == nullptr || frames[f]->size() != n) {
      throw InvalidInput("temporal fusion: frame " + std::to_string(f) + " has " +
                         std::to_string(frames[f] ? frames[f]->size() : 0) + " pixels, expected " +
                         std::to_string(width) + "x" + std::to_string(height));
    }
  }
  out.width = width;
  out.height = height;
  out.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.kept = out.rejected_vanished = out.rejected_deviation = out.never_measured = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi = std::numeric_limits<std::int32_t>::min();
    std::size_t measured = 0;
    double sum = 0.0;
    for (const auto* frame : frames) {
      const double z = (*frame)[i];
      const std::int32_t layer = model_.layer(z);
      if (layer == kNoLayer) continue;
      lo = std::min(lo, layer);
      hi = std::max(hi, layer);
      sum += z;
      ++measured;
    }
    if (measured == 0) {
      ++out.never_measured;
    } else if (measured < frames.size()) {
      ++out.rejected_vanished;  // Lambda(0) = -infinity makes Delta infinite
    } else if (hi - lo > params_.max_layer_deviation) {
      ++out.rejected_deviation;
    } else {
      out.depth[i] = static_cast<float>(sum / double(measured));
      ++out.kept;
    }
  }
}

}  // namespace afford::perception
