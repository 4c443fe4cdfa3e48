// afford_msgs/Primitive <-> domain::Primitive, the one pair of conversions every reader and
// writer of /afford/primitives uses. The round trip is tested in
// tests/unit/foundation/test_conversions.cpp.
#pragma once

#include "afford/domain/primitive.hpp"
#include "afford_msgs/msg/Primitive.h"

namespace afford::dds {

void to_msg(const domain::Primitive& in, afford_msgs::msg::Primitive& out);
// Throws InvalidInput naming the primitive and the field at fault (type, parameter count, pose,
// boundary, extents, scores, up, area: see domain::primitive_fault).
domain::Primitive from_msg(const afford_msgs::msg::Primitive& in);

}  // namespace afford::dds
