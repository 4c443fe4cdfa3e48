// A picture of a cloud for a person to see what arrived.
#pragma once

#include <string>

namespace afford::cloud {
struct Cloud;
}  // namespace afford::cloud

namespace afford::monitor {

// Colour and depth of an organized cloud side by side (near = bright) to the PNG `path`. Throws
// InvalidInput for an unorganized cloud or a file that cannot be written.
void write_snapshot(const cloud::Cloud& cloud, const std::string& path);

}  // namespace afford::monitor
