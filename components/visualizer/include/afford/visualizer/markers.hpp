// Affordances to and from the wire for drawing: an AffordanceArray's poses, and the MarkerArray
// rviz2 shows them by (render.hpp's drawing, as line lists).
#pragma once

#include <vector>

#include "afford/visualizer/render.hpp"
#include "afford_msgs/msg/AffordanceArray.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace afford::visualizer {

// Affordances of a message (poses in its header's frame). Throws InvalidInput for a bad pose.
std::vector<DrawnAffordance> from_msg(const afford_msgs::msg::AffordanceArray& in);

// One LINE_LIST marker per label (namespace = label) with per-vertex colours, in header's frame;
// a DELETEALL first, so labels gone since the last message disappear.
void to_markers(const std::vector<DrawnAffordance>& affordances, const RenderParams& params,
                const std_msgs::msg::Header& header, visualization_msgs::msg::MarkerArray& out);

}  // namespace afford::visualizer
