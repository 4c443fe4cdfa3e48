// Cloud files as read_cloud_file takes them: our own PCD reader, and the header check that
// stands between a PLY file and PCL's PLYReader.
//
// PCD is read here, not by PCL's PCDReader: PCL 1.13 crashes on some malformed files (a text
// file without a header segfaults it, a header whose WIDTH runs into HEIGHT dereferences null, a
// fuzzed binary file made it ask for a 68 TB string: all found by fuzz_pcd) and accepts others
// silently (a header without SIZE/TYPE yields an empty cloud). The format is small: a text header,
// then the points row-major (binary), as text (ascii), or LZF-compressed field by field
// (binary_compressed); every size is checked against the file before anything is allocated.
#pragma once

#include <string>

#include "afford/common/cloud_message.hpp"
#include "afford/common/geometry.hpp"

namespace afford::scene_source {

// The cloud in a PCD file (ascii, binary or binary_compressed; PCD v0.7), every field kept but
// PCL's "_" padding, whose bytes stay as gaps in point_step. frame_id is left empty; is_dense
// says whether every x, y and z is finite. Throws InvalidInput naming the file, the header line
// and the field or value at fault. `viewpoint`, when given, receives the header's VIEWPOINT as a
// pose (identity when there is none).
cloud::CloudMessage read_pcd_file(const std::string& path, geometry::Pose3* viewpoint = nullptr);

// Throws InvalidInput unless the file starts like a PLY file PCL's PLYReader can take ("ply", a
// format line, element and property lines, "end_header"; x, y and z; colours as red, green,
// blue).
void check_ply_file(const std::string& path);

}  // namespace afford::scene_source
