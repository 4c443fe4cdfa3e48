// CloudMessage: the layout of sensor_msgs/PointCloud2 as a plain struct, without DDS or PCL,
// and its validation. The DDS layer moves the IDL type's buffers into it; PCL-facing code
// decodes it (point_cloud.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace afford::cloud {

// sensor_msgs/PointField datatypes.
enum class Datatype : std::uint8_t {
  Int8 = 1,
  Uint8 = 2,
  Int16 = 3,
  Uint16 = 4,
  Int32 = 5,
  Uint32 = 6,
  Float32 = 7,
  Float64 = 8,
};

// Size in bytes of one element of `datatype`, or 0 when the datatype is unknown.
std::size_t datatype_size(std::uint8_t datatype);
const char* datatype_name(std::uint8_t datatype);

struct FieldDescription {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

struct CloudMessage {
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  std::string frame_id;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<FieldDescription> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;

  std::size_t point_count() const { return std::size_t(width) * height; }
  // The field called `name`, or nullptr.
  const FieldDescription* find_field(const std::string& name) const;
};

// Limits on a cloud's fields (a camera's clouds have 3 to 10; PCL's widest point type 16).
constexpr std::size_t kMaxFields = 64;
constexpr std::size_t kMaxFieldName = 64;

// Throws InvalidInput naming the field and value at fault when the layout cannot be read:
// big-endian data, an unknown datatype, a field reaching past point_step, a row_step below
// width * point_step, a data size other than row_step * height, duplicate field names, or a
// missing or non-floating-point x, y or z. Also refused, as what no sensor sends and what would
// make decoding allocate far more than the sample: more than kMaxFields fields, field names that
// are not 1..kMaxFieldName letters, digits, '_', '-' or '.', and fields holding more values per
// point than point_step has bytes (fields overlapping each other).
void validate(const CloudMessage& message);

}  // namespace afford::cloud
