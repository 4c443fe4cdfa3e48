// The wire's domain types <-> their messages: afford_msgs/Primitive <-> domain::Primitive and
// afford_msgs/SurfacePatch <-> domain::SurfacePatch, the one pair of conversions every reader and
// writer of /afford/primitives and /afford/patches uses, and afford_msgs/Hypothesis ->
// domain::HypothesisView, the one decoder of /afford/hypotheses and /afford/reachable. Tested in
// tests/unit/foundation/test_conversions.cpp.
#pragma once

#include "afford/domain/hypothesis.hpp"
#include "afford/domain/primitive.hpp"
#include "afford/domain/surface_patch.hpp"
#include "afford_msgs/msg/Hypothesis.h"
#include "afford_msgs/msg/Primitive.h"
#include "afford_msgs/msg/SurfacePatch.h"

namespace afford::dds {

void to_msg(const domain::Primitive& in, afford_msgs::msg::Primitive& out);
// Throws InvalidInput naming the primitive and the field at fault (type, parameter count, pose,
// boundary, extents, scores, up, area: see domain::primitive_fault).
domain::Primitive from_msg(const afford_msgs::msg::Primitive& in);

void to_msg(const domain::SurfacePatch& in, afford_msgs::msg::SurfacePatch& out);
// Throws InvalidInput naming the patch and the field at fault: a frame, point or vector that is
// not finite, a zero normal (the decoded normal is unit), curvatures, area or radius that are not
// finite, a negative area or radius.
domain::SurfacePatch from_msg(const afford_msgs::msg::SurfacePatch& in);

// Throws InvalidInput naming the hypothesis and the field at fault: no end-effector pose, a pose
// that is not finite or whose quaternion is far from unit, a sample with another number of poses,
// a non-finite certainty or existence.
domain::HypothesisView from_msg(const afford_msgs::msg::Hypothesis& in);

}  // namespace afford::dds
