// A plate that is a ring — a valve's handwheel, a steering wheel, a hoop: a rim of thin tube
// around a hole that only spokes cross — described as a torus (Primitive::Type::Torus).
//
// In the plate's plane, about the centre of a circle fitted (Kasa's algebraic fit) to the
// outermost point of each of 72 angular sectors (refitted without the few sectors where something
// attached to the rim sticks out):
//   - the outline is a circle: those points lie within max_outline_rms of it (relative to its
//     radius R_out; a square's corners give ~0.1);
//   - the rim is the outermost run of radii, in steps of R_out / 32, at which at least
//     min_rim_occupancy of the sectors hold a point; its inner edge is r_in;
//   - inside it lies a hole: between 0.3 R_out and r_in the sectors hold a point at most
//     max_hole_occupancy of the time on average (spokes cover a tenth; a disc all);
//   - the rim is at most max_rim_width of R_out wide.
// Seen from the front, the tube's pixels spread evenly over the band [R - r, R + r] about the
// centre: the torus's major radius R is their mean distance, the tube's radius r sqrt(3) times its
// standard deviation, its axis the plate's normal; a tube seen from the front shows its surface at pi r / 4
// in front of its centre on average (the mean of sqrt(r^2 - y^2) over y in [-r, r]), so the centre lies that
// far behind the rim points' mean offset from the plane. Its pixels are the rim's (spokes and hub are left
// out); circular is the share of the sectors the rim covers.
#pragma once

#include <optional>

#include "afford/common/point_cloud.hpp"
#include "afford/domain/primitive.hpp"
#include "afford/perception/plane_segmentation.hpp"

namespace afford::perception::detail {

struct RingParams {
  double max_outline_rms = 0.05;
  double min_rim_occupancy = 0.5;
  double max_hole_occupancy = 0.35;
  double max_rim_width = 0.4;
  int min_rim_pixels = 200;
};

// The ring `region` is, in the cloud's frame, or nothing: its type, parameters, frame, extents,
// circular score, fit residual and pixels (the caller adds what every primitive has alike: area,
// planar score).
std::optional<domain::Primitive> describe_ring(const cloud::Cloud& cloud, const PlaneRegion& region,
                                               const RingParams& params = {});

}  // namespace afford::perception::detail
