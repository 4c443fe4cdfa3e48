#include "afford/perception/depth_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "afford/common/error.hpp"

namespace afford::perception {

DepthModel::DepthModel(const DepthModelParams& params)
    : DepthModel(params.near, params.far,
                 params.max_layer > 0 ? (1.0 / params.near - 1.0 / params.far) / params.max_layer : 0.0) {
  if (params.max_layer <= 0) {
    throw InvalidInput("depth model: max_layer = " + std::to_string(params.max_layer) + " must be positive");
  }
}

DepthModel::DepthModel(double near, double far, double step) : near_(near), far_(far), step_(step) {
  if (!(near > 0.0) || !(far > near) || !(step > 0.0)) {
    throw InvalidInput(
        "depth model: need 0 < near < far and a positive step; got near = " + std::to_string(near) +
        " m, far = " + std::to_string(far) + " m, step = " + std::to_string(step) + " 1/m");
  }
  max_layer_ = static_cast<std::int32_t>(std::lround((1.0 / near_ - 1.0 / far_) / step_));
}

DepthModel DepthModel::from_step(double near, double far, double inverse_depth_step) {
  return DepthModel(near, far, inverse_depth_step);
}

DepthModel DepthModel::fit(std::vector<double> depths, double resolution, double near, double far,
                           Quantization quantization) {
  depths.erase(
      std::remove_if(depths.begin(), depths.end(), [](double z) { return !(std::isfinite(z) && z > 0.0); }),
      depths.end());
  std::sort(depths.begin(), depths.end());
  depths.erase(std::unique(depths.begin(), depths.end()), depths.end());
  // A truncated value stands for the middle of the interval above it.
  if (quantization == Quantization::Truncate) {
    for (double& z : depths) z += 0.5 * resolution;
  }
  if (depths.size() < 20) {
    throw InvalidInput("depth model fit: " + std::to_string(depths.size()) +
                       " distinct depths; need at least 20 to find the layer spacing");
  }
  // Far away, layers are wider than the values' own resolution, so consecutive distinct values
  // are consecutive layers: their median inverse-depth gap is the step. Nearer, several layers
  // can round to one value or skip values, so only gaps where the layer spacing z^2 * step
  // exceeds twice the resolution are used.
  std::vector<double> w(depths.size());
  for (std::size_t k = 0; k < depths.size(); ++k) w[k] = 1.0 / depths[k];
  std::vector<double> gaps;
  for (std::size_t k = depths.size() / 2; k + 1 < depths.size(); ++k) gaps.push_back(w[k] - w[k + 1]);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  double step = gaps[gaps.size() / 2];
  // Index the values from the farthest one, each by the number of steps to its farther
  // neighbour (gaps are one layer, or a few where the scene left layers empty), then fit
  // inverse depth against index by weighted least squares, each value weighted by its precision
  // z^4 (rounding z by `resolution` moves 1/z by resolution / z^2). Values whose layers are
  // closer than twice the resolution are left out: rounding merges their layers.
  std::vector<double> index(w.size(), 0.0);
  std::vector<bool> usable(w.size(), false);
  for (std::size_t k = 0; k < w.size(); ++k) usable[k] = 2.0 * resolution / (depths[k] * depths[k]) < step;
  for (int iteration = 0; iteration < 3; ++iteration) {
    double n = 0.0;
    for (std::size_t k = w.size() - 1; k-- > 0;) {
      n += std::max(1.0, std::round((w[k] - w[k + 1]) / step));
      index[k] = n;
    }
    double s_w = 0, s_n = 0, s_nn = 0, s_nw = 0, s_y = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
      if (!usable[k]) continue;
      const double weight = std::pow(depths[k], 4);
      s_w += weight;
      s_n += weight * index[k];
      s_nn += weight * index[k] * index[k];
      s_nw += weight * index[k] * w[k];
      s_y += weight * w[k];
    }
    const double det = s_w * s_nn - s_n * s_n;
    if (!(det > 0.0)) break;
    step = (s_w * s_nw - s_n * s_y) / det;
  }
  // The lattice phase: the mean offset of the usable values from their indexed layers.
  double phase_sum = 0.0, phase_weight = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (!usable[k]) continue;
    const double weight = std::pow(depths[k], 4);
    phase_sum += weight * (w[k] - index[k] * step);
    phase_weight += weight;
  }
  const double anchor = phase_sum / phase_weight;
  // Put the lattice phase at the near plane: N moves to the first layer at or in front of it.
  const double n_near = std::ceil((1.0 / near - anchor) / step - 1e-9);
  const double near_on_layer = 1.0 / (anchor + n_near * step);
  return DepthModel(near_on_layer, far, step);
}

double DepthModel::depth(std::int32_t layer) const { return 1.0 / (1.0 / near_ - layer * step_); }

double DepthModel::layer_range(std::int32_t layer) const { return depth(layer + 1) - depth(layer - 1); }

bool DepthModel::adjacent(double z_u, double z_v) const {
  const std::int32_t a = this->layer(z_u), b = this->layer(z_v);
  if (a == kNoLayer || b == kNoLayer) return false;
  return std::abs(a - b) <= 2;
}

}  // namespace afford::perception
