// The depth model of structured-light sensors (whole-body paper, II "Depth model", eqs. 1-3).
//
// A Kinect v1 / Xtion measures disparity in fixed sub-pixel steps, so depths fall on discrete
// iso-disparity layers: equally spaced in inverse depth, 1/z_i = 1/N - i * step. The layer index
// Lambda(z) (eq. 1) counts layers from the near clipping plane N; the layer range
// Gamma(i) = Lambda^-1(i + 1) - Lambda^-1(i - 1) (eq. 2) is the depth span of a layer and its two
// neighbours; two pixels are adjacent, Theta = 1 (eq. 3), when their layers differ by at most 2.
// Everything is in metres.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace afford::perception {

// Lambda(0) := -infinity in the paper: the index of "no measurement" (zero, NaN, out of range).
inline constexpr std::int32_t kNoLayer = std::numeric_limits<std::int32_t>::min();

struct DepthModelParams {
  // The paper's ASUS Xtion Pro (Fig. 3): N = 315 mm, F = 9870 mm, L_max = 820.
  double near = 0.315;           // N [m]
  double far = 9.870;            // F [m]
  std::int32_t max_layer = 820;  // L_max

  template <class Visitor>
  void visit(Visitor& v) {
    v("near", near, "near clipping plane N [m] (whole-body paper Fig. 3: 0.315)");
    v("far", far, "far clipping plane F [m] (Fig. 3: 9.870)");
    v("max_layer", max_layer, "number of layers L_max between N and F (Fig. 3: 820)");
  }
};

class DepthModel {
 public:
  // Layers equally spaced in inverse depth from N (layer 0) to F (layer L_max).
  explicit DepthModel(const DepthModelParams& params = {});
  // The same model from its inverse-depth step [1/m] per layer and the near plane; L_max follows
  // from `far`.
  static DepthModel from_step(double near, double far, double inverse_depth_step);

  // How a driver turned layer depths into the values it wrote.
  enum class Quantization {
    Round,     // nearest multiple of the resolution
    Truncate,  // next multiple below (OpenNI's Kinect v1 driver, as the PCL grabber frames show)
  };
  // Fits the layers to depths a sensor actually produced, e.g. every distinct value of its
  // depth images. `resolution` is the quantization of the values themselves (a driver writing
  // integer millimetres: 0.001 m). Throws InvalidInput with fewer than 20 distinct depths.
  static DepthModel fit(std::vector<double> depths, double resolution, double near, double far,
                        Quantization quantization = Quantization::Round);

  // Lambda(z) (eq. 1): the nearest layer, or kNoLayer for z <= 0, NaN or outside [N, F].
  // Inline: it runs for every pixel of a frame and for the neighbours the flood fills test.
  std::int32_t layer(double z) const {
    if (!(z > 0.0) || !std::isfinite(z) || z < near_ * (1.0 - 1e-9) || z > far_ * (1.0 + 1e-9))
      return kNoLayer;
    // Non-negative here (z >= N), so adding 0.5 and truncating rounds (std::lround is 5x slower).
    return static_cast<std::int32_t>((1.0 / near_ - 1.0 / z) / step_ + 0.5);
  }
  // Lambda^-1(i): the depth of layer i [m].
  double depth(std::int32_t layer) const;
  // Gamma(i) (eq. 2) [m].
  double layer_range(std::int32_t layer) const;
  // Theta (eq. 3): true when both depths are measured and their layers differ by <= 2.
  bool adjacent(double z_u, double z_v) const;

  double near() const { return near_; }
  double far() const { return far_; }
  double inverse_depth_step() const { return step_; }
  std::int32_t max_layer() const { return max_layer_; }

 private:
  DepthModel(double near, double far, double step);
  double near_, far_, step_;
  std::int32_t max_layer_;
};

}  // namespace afford::perception
