// Readers for real captured data: PCD and PLY clouds, organized depth images (16-bit PNG, TIFF,
// PGM) with intrinsics, raw Kinect disparity (NYU Depth v2), intrinsics XML (PCL grabber),
// IMU text files (stair-perception). Every reader throws InvalidInput naming the file and the
// reason when the file is missing, truncated or malformed.
#pragma once

#include <string>

#include "afford/common/geometry.hpp"
#include "afford/scene_source/frame.hpp"

namespace afford::scene_source {

// PCD (ascii, binary, binary_compressed) or PLY, by extension. All fields are kept.
// Points stored as (0, 0, 0) — how some drivers write invalid pixels although the header
// claims a dense cloud — are turned into NaN: no real camera measures its own centre.
// `viewpoint`, when given, receives a PCD's VIEWPOINT (identity for PLY files and PCDs without
// one); write_pcd_file stores X_WC there.
cloud::CloudMessage read_cloud_file(const std::string& path, geometry::Pose3* viewpoint = nullptr);

// How raw depth image values become metres.
struct DepthEncoding {
  // "scale": z = raw * scale (TUM: 1/5000, Kinect TIFF/PNG in mm: 0.001).
  // "kinect_disparity": z = disparity_numerator / (disparity_offset - raw) for
  //   raw < disparity_max_valid (NYU Depth v2: 351.3 / (1092.5 - raw), raw < 1092).
  std::string kind = "scale";
  double scale = 0.001;
  double disparity_numerator = 351.3;
  double disparity_offset = 1092.5;
  double disparity_max_valid = 1092.0;
  // Byte order of 16-bit samples: "false" as decoded, "true" swapped, "auto" (the default)
  // swaps kinect_disparity images whose values only fit the Kinect's 11-bit range (<= 2047)
  // when swapped. The NYU Depth v2 PGM stores little-endian samples although PGM is
  // big-endian: decoded as PGM its values reach 65287, swapped they span 839..2047.
  std::string swap_bytes = "auto";
  // Depths outside [min_depth, max_depth] are invalid [m].
  double min_depth = 0.1;
  double max_depth = 20.0;

  template <class Visitor>
  void visit(Visitor& v) {
    v("kind", kind, "scale or kinect_disparity");
    v("scale", scale, "metres per raw unit (kind: scale)");
    v("disparity_numerator", disparity_numerator, "z = numerator / (offset - raw) [m]");
    v("disparity_offset", disparity_offset, "raw disparity offset");
    v("disparity_max_valid", disparity_max_valid, "raw values at or above are invalid");
    v("swap_bytes", swap_bytes, "16-bit byte order: auto, true, false");
    v("min_depth", min_depth, "nearest valid depth [m]");
    v("max_depth", max_depth, "farthest valid depth [m]");
  }
};

// An organized cloud from a 16-bit single-channel depth image (PNG, TIFF, PGM; zero = invalid)
// and pinhole intrinsics, in the camera optical frame. `color_path`, when not empty, names an
// 8-bit colour image registered to the depth image (same size) whose colours are attached.
cloud::CloudMessage read_depth_image(const std::string& path, const Intrinsics& intrinsics,
                                     const DepthEncoding& encoding, const std::string& color_path = "");

// The <depth> intrinsics of a PCL grabber XML file (focal_length_x/y, principal_point_x/y).
Intrinsics read_grabber_intrinsics(const std::string& path);
// The z_multiplication_factor of a PCL grabber XML file (metres per raw unit).
double read_grabber_depth_scale(const std::string& path);

// The accelerometer reading of a stair-perception IMU text file (lines "Euler[0-2],Acc[0-2],...";
// accelerations in milli-g), as specific force in m/s^2 in the sensor frame.
Eigen::Vector3d read_imu_acceleration(const std::string& path);

// Writes `cloud` as a binary PCD file that read_cloud_file() (and PCL) reads back with every field
// and byte unchanged; gaps between fields become "_" padding fields. VIEWPOINT holds X_WC
// (tx ty tz qw qx qy qz), so a replaying program knows where the camera stood.
void write_pcd_file(const cloud::CloudMessage& cloud, const geometry::Pose3& X_WC, const std::string& path);

}  // namespace afford::scene_source
