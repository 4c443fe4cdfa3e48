#include "afford/common/cloud_message.hpp"

#include <algorithm>
#include <set>

#include "afford/common/error.hpp"

namespace afford::cloud {

std::size_t datatype_size(std::uint8_t datatype) {
  switch (static_cast<Datatype>(datatype)) {
    case Datatype::Int8:
    case Datatype::Uint8:
      return 1;
    case Datatype::Int16:
    case Datatype::Uint16:
      return 2;
    case Datatype::Int32:
    case Datatype::Uint32:
    case Datatype::Float32:
      return 4;
    case Datatype::Float64:
      return 8;
  }
  return 0;
}

const char* datatype_name(std::uint8_t datatype) {
  static const char* const names[] = {"unknown", "INT8",   "UINT8",   "INT16",  "UINT16",
                                      "INT32",   "UINT32", "FLOAT32", "FLOAT64"};
  return datatype >= 1 && datatype <= 8 ? names[datatype] : names[0];
}

const FieldDescription* CloudMessage::find_field(const std::string& name) const {
  for (const auto& field : fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

void validate(const CloudMessage& m) {
  const std::string prefix = "PointCloud2 (" + std::to_string(m.width) + "x" + std::to_string(m.height) +
                             ", frame '" + printable(m.frame_id, 64) + "'): ";
  // Fields bound what decoding allocates: every field is decoded for every point, so 20 000
  // one-byte fields sharing one offset made a 300 kB cloud ask for 49 GB. At most kMaxFields
  // fields whose values fit the point_step together keep the decoded cloud within 8 doubles per
  // byte of data.
  if (m.fields.size() > kMaxFields) {
    throw InvalidInput(prefix + std::to_string(m.fields.size()) + " fields; at most " +
                       std::to_string(kMaxFields) + " are accepted");
  }
  std::uint64_t values_per_point = 0;
  for (const auto& field : m.fields) values_per_point += field.count;
  if (values_per_point > m.point_step) {
    throw InvalidInput(prefix + "the fields hold " + std::to_string(values_per_point) +
                       " values per point in a point_step of " + std::to_string(m.point_step) +
                       " bytes (overlapping fields)");
  }
  // An empty cloud is height 0 or 1 with width 0; a width 0 with a large height passes every size
  // check below and made a reader loop over billions of empty rows (found by fuzz_point_cloud2).
  if ((m.width == 0 && m.height > 1) || (m.height == 0 && m.width > 0)) {
    throw InvalidInput(prefix + "width " + std::to_string(m.width) + " x height " + std::to_string(m.height) +
                       ": an empty cloud has width 0 and height 0 or 1");
  }
  if (m.is_bigendian) {
    throw InvalidInput(prefix + "is_bigendian = true: big-endian data is not supported");
  }
  std::set<std::string> names;
  for (const auto& field : m.fields) {
    if (!is_name(field.name, kMaxFieldName, "_-.")) {
      throw InvalidInput(prefix + "field name '" + printable(field.name, kMaxFieldName) + "' is not 1.." +
                         std::to_string(kMaxFieldName) + " letters, digits, '_', '-' or '.'");
    }
    const std::size_t size = datatype_size(field.datatype);
    if (size == 0) {
      throw InvalidInput(prefix + "field '" + field.name + "' has unknown datatype " +
                         std::to_string(field.datatype) + " (valid: 1..8)");
    }
    if (field.count == 0) {
      throw InvalidInput(prefix + "field '" + field.name + "' has count 0");
    }
    if (!names.insert(field.name).second) {
      throw InvalidInput(prefix + "field '" + field.name + "' appears twice");
    }
    const std::uint64_t end = std::uint64_t(field.offset) + std::uint64_t(size) * field.count;
    if (end > m.point_step) {
      throw InvalidInput(prefix + "point_step " + std::to_string(m.point_step) + " is smaller than field '" +
                         field.name + "' (offset " + std::to_string(field.offset) + ", " +
                         std::to_string(size * field.count) + " bytes, ends at " + std::to_string(end) + ")");
    }
  }
  for (const char* axis : {"x", "y", "z"}) {
    const FieldDescription* field = m.find_field(axis);
    if (field == nullptr) throw InvalidInput(prefix + "has no field '" + axis + "'");
    if (field->datatype != std::uint8_t(Datatype::Float32) &&
        field->datatype != std::uint8_t(Datatype::Float64)) {
      throw InvalidInput(prefix + "field '" + axis + "' has datatype " + datatype_name(field->datatype) +
                         "; expected FLOAT32 or FLOAT64");
    }
  }
  const std::uint64_t min_row = std::uint64_t(m.width) * m.point_step;
  if (m.row_step < min_row) {
    throw InvalidInput(prefix + "row_step " + std::to_string(m.row_step) +
                       " is smaller than width * point_step = " + std::to_string(min_row));
  }
  const std::uint64_t expected = std::uint64_t(m.row_step) * m.height;
  if (m.data.size() != expected) {
    throw InvalidInput(prefix + "data holds " + std::to_string(m.data.size()) +
                       " bytes; row_step * height = " + std::to_string(expected));
  }
}

}  // namespace afford::cloud
