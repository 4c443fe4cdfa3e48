// Checks a PCD file's header and data size before PCL parses it: PCL 1.13 crashes on some
// malformed files (a text file without a header segfaults it) and accepts others silently
// (a header without SIZE/TYPE yields an empty cloud).
#pragma once

#include <string>

namespace afford::scene_source {

// Throws InvalidInput naming the file, the header line and the field at fault.
void check_pcd_file(const std::string& path);
// Throws InvalidInput unless the file starts like a PLY file ("ply", a format line,
// "end_header").
void check_ply_file(const std::string& path);

}  // namespace afford::scene_source
