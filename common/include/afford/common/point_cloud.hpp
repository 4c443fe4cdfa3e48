// Decoding a CloudMessage (sensor_msgs/PointCloud2 layout) into a PCL cloud and back.
// Includes PCL: only code that handles points includes this header.
#pragma once

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>
#include <vector>

#include "afford/common/cloud_message.hpp"

namespace afford::cloud {

// A field that is neither x, y, z nor colour (e.g. mOSD's `label`), kept per point so it can be
// passed through. values[i * count + k] is element k of point i, converted to double (exact for
// every integer type up to 32 bits and for FLOAT32).
struct ExtraChannel {
  std::string name;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
  std::vector<double> values;
};

struct Cloud {
  std::string frame_id;
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  // Organized when points.height > 1. Invalid points have NaN coordinates.
  pcl::PointCloud<pcl::PointXYZRGBA> points;
  // Whether the message carried an rgb or rgba field (else colours are white).
  bool has_color = false;
  std::vector<ExtraChannel> extras;

  const ExtraChannel* find_extra(const std::string& name) const;
  // Number of points with finite x, y and z.
  std::size_t finite_count() const;
};

// Makes invalid (NaN) every point with a coordinate beyond `max_abs` metres, which no sensor
// measures: overflowed or hostile values such as 3e38 would overflow the integer grids and
// windows of the stages after. Returns how many points it invalidated.
std::size_t invalidate_beyond(Cloud& cloud, float max_abs);

// An unorganized cloud (height 1: a PCD written by another tool with its invalid points dropped,
// a cloud filtered or merged) organized again as the depth image of a pinhole camera at the
// cloud's origin looking along +z, the optical frame's convention, so that the stages that need
// pixel neighbours can run on it. The focal length is chosen so that the points fill the image:
// the pixel pitch is the square root of the image-plane area the points cover (measured on a
// 128 x 128 occupancy grid over the central 98 % of x/z and y/z) over their count, widened by
// 15 % so that pixels between points are rarely empty; the image is capped at max_pixels. Each
// pixel takes its nearest point (a z-buffer) with its extra channels (0 in an empty pixel).
struct OrganizeResult {
  std::string refused;                           // why the cloud could not be organized (empty on success)
  double focal = 0.0;                            // of the virtual camera [px]
  std::size_t points = 0, kept = 0, hidden = 0;  // input points; placed; behind a nearer one in their pixel
  std::uint32_t width = 0, height = 0;           // of the image
  // "unorganized cloud of N points organized as a WxH depth image (...)", or why it was not.
  std::string describe() const;
};
OrganizeResult organize(const Cloud& in, Cloud& out, std::size_t max_pixels = 1280 * 960);

// Validates (see validate()) and decodes `message` into `out`, reusing out's buffers.
// Colour comes from a field named rgb or rgba, FLOAT32 (PCL's packed float) or UINT32.
// Throws InvalidInput naming the field at fault.
void decode(const CloudMessage& message, Cloud& out);
Cloud decode(const CloudMessage& message);

// Encodes `cloud` as x, y, z (FLOAT32), rgb (FLOAT32, packed as PCL and rviz2 expect) when
// has_color, then every extra channel with its own datatype; little-endian, no padding rows.
void encode(const Cloud& cloud, CloudMessage& out);
CloudMessage encode(const Cloud& cloud);

// The same layout, from PCL's own container (as PCL's PCD and PLY readers fill it).
CloudMessage from_pcl(const pcl::PCLPointCloud2& pcl_cloud);

}  // namespace afford::cloud
