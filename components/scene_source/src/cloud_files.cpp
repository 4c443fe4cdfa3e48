#include "cloud_files.hpp"

#include <pcl/io/lzf.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "afford/common/error.hpp"

namespace afford::scene_source {
namespace {

// A header is a few hundred bytes; anything longer without DATA is not a PCD file.
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;
// PointCloud2's point_step is 32 bits; no sensor's point comes near 16 MiB.
constexpr std::uint64_t kMaxPointBytes = 16u << 20;
// LZF codes at most 264 bytes of output with a 3-byte back-reference (liblzf's format): a
// binary_compressed block claiming more than 88 times its compressed size is not LZF.
constexpr std::uint64_t kMaxLzfRatio = 88;

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  std::string t;
  while (in >> t) tokens.push_back(t);
  return tokens;
}

std::uint64_t parse_count(const std::string& path, int line, const std::string& key,
                          const std::string& value) {
  if (value.empty() || value.size() > 12 || !std::all_of(value.begin(), value.end(), ::isdigit)) {
    throw InvalidInput(path + ":" + std::to_string(line) + ": " + key + " '" + value +
                       "' is not a non-negative integer");
  }
  return std::stoull(value);
}

struct PcdField {
  std::string name;
  char type = 'F';            // I, U or F
  std::uint32_t size = 4;     // bytes of one value
  std::uint32_t count = 1;    // values per point
  std::uint32_t offset = 0;   // within the point
  std::uint8_t datatype = 0;  // sensor_msgs/PointField
  std::uint32_t bytes() const { return size * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint32_t width = 0, height = 1;
  std::uint64_t points = 0;
  std::uint32_t point_size = 0;
  std::uint64_t values_per_point = 0;
  std::string data;              // ascii, binary or binary_compressed
  int data_line = 0;             // the DATA line's number
  std::uint64_t data_bytes = 0;  // the file's bytes after the DATA line
  // VIEWPOINT tx ty tz qw qx qy qz (identity when the header has none).
  Eigen::Vector3d viewpoint_t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond viewpoint_q = Eigen::Quaterniond::Identity();
};

std::uint8_t datatype_of(char type, std::uint32_t size) {
  using cloud::Datatype;
  switch (type) {
    case 'F':
      return std::uint8_t(size == 4 ? Datatype::Float32 : Datatype::Float64);
    case 'U':
      return std::uint8_t(size == 1 ? Datatype::Uint8 : size == 2 ? Datatype::Uint16 : Datatype::Uint32);
    default:
      return std::uint8_t(size == 1 ? Datatype::Int8 : size == 2 ? Datatype::Int16 : Datatype::Int32);
  }
}

// A PCD header's lines by key (COLUMNS read as FIELDS), with the line each came from.
struct HeaderLines {
  std::string path;
  std::map<std::string, std::vector<std::string>> values;
  std::map<std::string, int> line_of;

  bool has(const char* key) const { return values.count(key) > 0; }
  int line(const char* key) const {
    const auto it = line_of.find(key);
    return it == line_of.end() ? 0 : it->second;
  }
  // "<path>:<line>: ", for a message about the line of `key`.
  std::string where(const char* key) const { return path + ":" + std::to_string(line(key)) + ": "; }
  const std::vector<std::string>& require(const char* key) const {
    auto it = values.find(key);
    if (it == values.end() || it->second.empty()) {
      throw InvalidInput(path + ": PCD header has no " + std::string(key) + " line");
    }
    return it->second;
  }
};

// Every line up to DATA: PCD v0.7's keys only, each with its number of values.
HeaderLines read_header_lines(const std::string& path, std::ifstream& in) {
  HeaderLines header{path, {}, {}};
  std::string line;
  int line_number = 0;
  std::size_t consumed = 0;
  while (true) {
    if (!std::getline(in, line)) {
      throw InvalidInput(path + ": not a PCD file: the header ends before its DATA line (after " +
                         std::to_string(line_number) + " lines)");
    }
    ++line_number;
    consumed += line.size() + 1;
    if (consumed > kMaxHeaderBytes)
      throw InvalidInput(path + ": not a PCD file: no DATA line in the first 64 KiB");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto tokens = split(line);
    if (tokens.empty()) continue;
    const std::string key = tokens[0];
    static const char* const known[] = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                        "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) ==
        std::end(known)) {
      throw InvalidInput(path + ":" + std::to_string(line_number) + ": not a PCD header line: '" +
                         line.substr(0, 60) + "'");
    }
    tokens.erase(tokens.begin());
    const bool single =
        key == "VERSION" || key == "WIDTH" || key == "HEIGHT" || key == "POINTS" || key == "DATA";
    if ((single && tokens.size() != 1) || (key == "VIEWPOINT" && tokens.size() != 7)) {
      throw InvalidInput(path + ":" + std::to_string(line_number) + ": " + key + " has " +
                         std::to_string(tokens.size()) + " values (expected " +
                         (single ? "1" : "7: tx ty tz qw qx qy qz") + ")");
    }
    header.values[key == "COLUMNS" ? "FIELDS" : key] = tokens;
    header.line_of[key == "COLUMNS" ? "FIELDS" : key] = line_number;
    if (key == "DATA") return header;
  }
}

// One field of FIELDS with its SIZE, TYPE and COUNT, checked, at `offset` bytes into a point.
PcdField parse_field(const HeaderLines& header, const std::vector<PcdField>& before, const std::string& name,
                     const std::string& size, const std::string& type, const std::string& count_text,
                     std::uint64_t offset) {
  if (size != "1" && size != "2" && size != "4" && size != "8") {
    throw InvalidInput(header.where("SIZE") + "field '" + name + "' has SIZE " + size +
                       " (expected 1, 2, 4 or 8)");
  }
  if (type != "I" && type != "U" && type != "F") {
    throw InvalidInput(header.where("TYPE") + "field '" + name + "' has TYPE " + type +
                       " (expected I, U or F)");
  }
  if (type == "F" && size != "4" && size != "8") {
    throw InvalidInput(header.where("TYPE") + "field '" + name + "' is F with SIZE " + size);
  }
  if (type != "F" && size == "8") {
    throw InvalidInput(header.where("TYPE") + "field '" + name + "' is " + type +
                       " with SIZE 8: PointCloud2 has no 64-bit integer type");
  }
  const std::uint64_t count = parse_count(header.path, header.line("COUNT"), "COUNT", count_text);
  if (count == 0) throw InvalidInput(header.where("COUNT") + "field '" + name + "' has COUNT 0");
  if (count > kMaxPointBytes) {
    throw InvalidInput(header.where("COUNT") + "field '" + name + "' has COUNT " + count_text + " (at most " +
                       std::to_string(kMaxPointBytes) + ")");
  }
  if (name != "_" &&
      std::any_of(before.begin(), before.end(), [&](const PcdField& f) { return f.name == name; })) {
    throw InvalidInput(header.where("FIELDS") + "field '" + name + "' appears twice");
  }
  PcdField f;
  f.name = name;
  f.type = type[0];
  f.size = static_cast<std::uint32_t>(std::stoul(size));
  f.count = static_cast<std::uint32_t>(count);
  f.offset = static_cast<std::uint32_t>(offset);
  f.datatype = datatype_of(f.type, f.size);
  return f;
}

// FIELDS, SIZE, TYPE and COUNT agreeing, each field checked; a point's size bounded.
void parse_fields(const HeaderLines& header, PcdHeader& h) {
  const auto& names = header.require("FIELDS");
  const auto& sizes = header.require("SIZE");
  const auto& types = header.require("TYPE");
  std::vector<std::string> counts(names.size(), "1");
  if (header.has("COUNT")) counts = header.values.at("COUNT");
  for (const auto& [key, values] : std::map<std::string, const std::vector<std::string>*>{
           {"SIZE", &sizes}, {"TYPE", &types}, {"COUNT", &counts}}) {
    if (values->size() != names.size()) {
      throw InvalidInput(header.where(key.c_str()) + key + " has " + std::to_string(values->size()) +
                         " entries for " + std::to_string(names.size()) + " FIELDS");
    }
  }
  std::uint64_t point_size = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const PcdField f = parse_field(header, h.fields, names[i], sizes[i], types[i], counts[i], point_size);
    point_size += std::uint64_t(f.size) * f.count;
    if (point_size > kMaxPointBytes) {
      throw InvalidInput(header.where("FIELDS") + "a point of over " + std::to_string(kMaxPointBytes) +
                         " bytes");
    }
    h.values_per_point += f.count;
    h.fields.push_back(f);
  }
  h.point_size = static_cast<std::uint32_t>(point_size);
}

// WIDTH x HEIGHT = POINTS, within PointCloud2's 32-bit sizes.
void parse_dimensions(const HeaderLines& header, PcdHeader& h) {
  const auto dimension = [&](const char* key) {
    const std::uint64_t v = parse_count(header.path, header.line(key), key, header.require(key)[0]);
    if (v > std::numeric_limits<std::uint32_t>::max()) {
      throw InvalidInput(header.where(key) + key + " " + std::to_string(v) +
                         " exceeds PointCloud2's 32 bits");
    }
    return static_cast<std::uint32_t>(v);
  };
  h.width = dimension("WIDTH");
  h.height = header.has("HEIGHT") ? dimension("HEIGHT") : 1;
  h.points = std::uint64_t(h.width) * h.height;
  if (header.has("POINTS") &&
      parse_count(header.path, header.line("POINTS"), "POINTS", header.values.at("POINTS")[0]) != h.points) {
    throw InvalidInput(header.path + ": WIDTH " + std::to_string(h.width) + " x HEIGHT " +
                       std::to_string(h.height) + " != POINTS " + header.values.at("POINTS")[0]);
  }
  if (std::uint64_t(h.width) * h.point_size > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidInput(header.where("WIDTH") + "a row of " + std::to_string(h.width) + " points x " +
                       std::to_string(h.point_size) + " bytes exceeds PointCloud2's 32-bit row_step");
  }
}

// VIEWPOINT tx ty tz qw qx qy qz: seven finite numbers, the quaternion of unit norm.
void parse_viewpoint(const HeaderLines& header, PcdHeader& h) {
  double v[7];
  const auto& tokens = header.values.at("VIEWPOINT");
  for (int i = 0; i < 7; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(tokens[i].c_str(), &end);
    if (end == tokens[i].c_str() || *end != '\0' || !std::isfinite(v[i])) {
      throw InvalidInput(header.where("VIEWPOINT") + "VIEWPOINT value " + std::to_string(i + 1) + " '" +
                         tokens[i].substr(0, 32) + "' is not a finite number");
    }
  }
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  // Written with 6 to 9 significant digits, a unit quaternion is within 1e-5 of norm 1.
  if (std::abs(norm - 1.0) > 1e-3) {
    throw InvalidInput(header.where("VIEWPOINT") + "VIEWPOINT quaternion (qw qx qy qz) has norm " +
                       std::to_string(norm) + ", not 1");
  }
  h.viewpoint_t = Eigen::Vector3d(v[0], v[1], v[2]);
  h.viewpoint_q = Eigen::Quaterniond(v[3] / norm, v[4] / norm, v[5] / norm, v[6] / norm);
}

// The header, every line checked: PCD v0.7's keys, each with its number of values, FIELDS,
// SIZE, TYPE and COUNT agreeing, WIDTH x HEIGHT = POINTS, and the data the header announces
// present in the file (binary: all of it; binary_compressed: its size header and block).
PcdHeader read_header(const std::string& path, std::ifstream& in) {
  const std::uint64_t file_size = std::filesystem::file_size(path);
  const HeaderLines header = read_header_lines(path, in);
  PcdHeader h;
  parse_fields(header, h);
  parse_dimensions(header, h);
  if (header.has("VIEWPOINT")) parse_viewpoint(header, h);
  h.data = header.require("DATA")[0];
  h.data_line = header.line("DATA");
  const std::uint64_t data_start = static_cast<std::uint64_t>(in.tellg());
  h.data_bytes = file_size >= data_start ? file_size - data_start : 0;
  const std::uint64_t remaining = h.data_bytes;
  if (h.data == "binary") {
    if (h.points > remaining / h.point_size) {  // by division: points x point_size may not fit 64 bits
      throw InvalidInput(path + ": truncated: binary data holds " + std::to_string(remaining) + " bytes, " +
                         std::to_string(h.points) + " points x " + std::to_string(h.point_size) +
                         " bytes need more");
    }
  } else if (h.data != "binary_compressed" && h.data != "ascii") {
    throw InvalidInput(header.where("DATA") + "DATA '" + h.data +
                       "' is not ascii, binary or binary_compressed");
  }
  return h;
}

cloud::CloudMessage empty_message(const PcdHeader& h) {
  cloud::CloudMessage m;
  m.width = h.width;
  m.height = h.height;
  m.point_step = h.point_size;
  m.row_step = h.width * h.point_size;
  for (const auto& f : h.fields) {
    if (f.name != "_") m.fields.push_back({f.name, f.offset, f.datatype, f.count});
  }
  return m;
}

void read_binary(const std::string& path, std::ifstream& in, const PcdHeader& h, cloud::CloudMessage& m) {
  m.data.resize(h.points * h.point_size);
  if (!in.read(reinterpret_cast<char*>(m.data.data()), static_cast<std::streamsize>(m.data.size()))) {
    throw InvalidInput(path + ": truncated: binary data ends before its " + std::to_string(m.data.size()) +
                       " bytes");
  }
}

// binary_compressed: two 32-bit sizes (compressed, uncompressed), then one LZF block holding
// the points field by field (all x, then all y, ...): transposed back to one point after another.
void read_compressed(const std::string& path, std::ifstream& in, const PcdHeader& h, cloud::CloudMessage& m) {
  const std::uint64_t remaining = h.data_bytes;
  std::uint32_t sizes[2] = {0, 0};
  if (remaining < 8 || !in.read(reinterpret_cast<char*>(sizes), 8)) {
    throw InvalidInput(path + ": truncated: binary_compressed data has no size header");
  }
  const std::uint64_t compressed = sizes[0], uncompressed = sizes[1];
  if (uncompressed % h.point_size != 0 || uncompressed / h.point_size != h.points) {  // no 64-bit product
    throw InvalidInput(path + ": binary_compressed uncompressed size " + std::to_string(uncompressed) +
                       " != POINTS " + std::to_string(h.points) + " x point size " +
                       std::to_string(h.point_size));
  }
  if (remaining - 8 < compressed) {
    throw InvalidInput(path + ": truncated: binary_compressed data holds " + std::to_string(remaining - 8) +
                       " bytes of " + std::to_string(compressed) + " compressed");
  }
  if (uncompressed > compressed * kMaxLzfRatio) {
    throw InvalidInput(path + ": binary_compressed claims " + std::to_string(uncompressed) + " bytes from " +
                       std::to_string(compressed) + ": beyond LZF's largest ratio (" +
                       std::to_string(kMaxLzfRatio) + ")");
  }
  if (uncompressed == 0) return;
  std::vector<char> block(compressed), columns(uncompressed);
  in.read(block.data(), static_cast<std::streamsize>(compressed));
  const unsigned int got = pcl::lzfDecompress(block.data(), static_cast<unsigned int>(compressed),
                                              columns.data(), static_cast<unsigned int>(uncompressed));
  if (got != uncompressed) {
    throw InvalidInput(path + ": binary_compressed block does not decompress to " +
                       std::to_string(uncompressed) + " bytes (LZF gave " + std::to_string(got) +
                       "): corrupt data");
  }
  m.data.resize(uncompressed);
  std::uint64_t column = 0;
  for (const auto& f : h.fields) {
    const std::uint32_t bytes = f.bytes();
    for (std::uint64_t p = 0; p < h.points; ++p) {
      std::memcpy(m.data.data() + p * h.point_size + f.offset, columns.data() + column + p * bytes, bytes);
    }
    column += h.points * bytes;
  }
}

template <class T>
void put(std::uint8_t* at, T value) {
  std::memcpy(at, &value, sizeof value);
}

// One ascii value of field `f` into `at`; false when it is not a number of the field's type.
bool parse_value(const std::string& text, const PcdField& f, std::uint8_t* at) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  if (f.type == 'F') {
    const double v = std::strtod(begin, &end);
    if (end == begin || *end != '\0') return false;
    if (f.size == 4)
      put(at, static_cast<float>(v));
    else
      put(at, v);
    return true;
  }
  if (f.type == 'U') {
    if (text[0] == '-') return false;
    const unsigned long long v = std::strtoull(begin, &end, 10);
    if (end == begin || *end != '\0' || errno == ERANGE || v > (~0ull >> (64 - 8 * f.size))) return false;
    if (f.size == 1)
      put(at, static_cast<std::uint8_t>(v));
    else if (f.size == 2)
      put(at, static_cast<std::uint16_t>(v));
    else
      put(at, static_cast<std::uint32_t>(v));
    return true;
  }
  const long long v = std::strtoll(begin, &end, 10);
  const long long limit = 1ll << (8 * f.size - 1);
  if (end == begin || *end != '\0' || errno == ERANGE || v < -limit || v >= limit) return false;
  if (f.size == 1)
    put(at, static_cast<std::int8_t>(v));
  else if (f.size == 2)
    put(at, static_cast<std::int16_t>(v));
  else
    put(at, static_cast<std::int32_t>(v));
  return true;
}

const char* type_name(const PcdField& f) {
  return f.type == 'F' ? "floating-point" : f.type == 'U' ? "unsigned integer" : "integer";
}

// ascii: one point per non-empty line, the values in FIELDS order, COUNT of each; lines after
// the last point are ignored, as PCL does.
void read_ascii(const std::string& path, std::ifstream& in, const PcdHeader& h, cloud::CloudMessage& m) {
  std::string line;
  int number = h.data_line;
  std::uint64_t point = 0;
  std::vector<std::uint8_t> row(h.point_size);
  while (point < h.points && std::getline(in, line)) {
    ++number;
    const auto values = split(line);
    if (values.empty()) continue;
    if (values.size() != h.values_per_point) {
      throw InvalidInput(path + ":" + std::to_string(number) + ": " + std::to_string(values.size()) +
                         " values, the header declares " + std::to_string(h.values_per_point) + " per point");
    }
    std::size_t v = 0;
    for (const auto& f : h.fields) {
      for (std::uint32_t k = 0; k < f.count; ++k, ++v) {
        if (!parse_value(values[v], f, row.data() + f.offset + k * f.size)) {
          throw InvalidInput(path + ":" + std::to_string(number) + ": field '" + f.name + "' value '" +
                             values[v].substr(0, 40) + "' is not a " + std::to_string(f.size) + "-byte " +
                             type_name(f) + " (TYPE " + f.type + ")");
        }
      }
    }
    m.data.insert(m.data.end(), row.begin(), row.end());
    ++point;
  }
  if (point < h.points) {
    throw InvalidInput(path + ": truncated: " + std::to_string(point) + " of " + std::to_string(h.points) +
                       " ascii points");
  }
}

template <class T>
bool all_finite(const cloud::CloudMessage& m, const cloud::FieldDescription& fx,
                const cloud::FieldDescription& fy, const cloud::FieldDescription& fz) {
  for (std::size_t i = 0; i < m.point_count(); ++i) {
    const std::uint8_t* p = m.data.data() + i * m.point_step;
    for (const auto* f : {&fx, &fy, &fz}) {
      T v;
      std::memcpy(&v, p + f->offset, sizeof v);
      if (!std::isfinite(v)) return false;
    }
  }
  return true;
}

}  // namespace

cloud::CloudMessage read_pcd_file(const std::string& path, geometry::Pose3* viewpoint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open file for reading");
  const PcdHeader h = read_header(path, in);
  if (viewpoint != nullptr) *viewpoint = geometry::Pose3(h.viewpoint_q, h.viewpoint_t);
  cloud::CloudMessage m = empty_message(h);
  if (h.data == "binary")
    read_binary(path, in, h, m);
  else if (h.data == "binary_compressed")
    read_compressed(path, in, h, m);
  else
    read_ascii(path, in, h, m);
  const auto* fx = m.find_field("x");
  const auto* fy = m.find_field("y");
  const auto* fz = m.find_field("z");
  if (fx && fy && fz && fx->datatype == fy->datatype && fy->datatype == fz->datatype) {
    if (fx->datatype == std::uint8_t(cloud::Datatype::Float32))
      m.is_dense = all_finite<float>(m, *fx, *fy, *fz);
    if (fx->datatype == std::uint8_t(cloud::Datatype::Float64))
      m.is_dense = all_finite<double>(m, *fx, *fy, *fz);
  }
  return m;
}

void check_ply_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open file for reading");
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) {
    throw InvalidInput(path + ": not a PLY file (no 'ply' magic line)");
  }
  // The header's grammar, checked line by line before PCL parses it: PCL's PLYReader asserts
  // (aborting the process) on some malformed headers, e.g. a blue property without red and green
  // (found by fuzz_ply).
  static const std::vector<std::string> kTypes = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                                  "float", "double", "int8",    "uint8",  "int16", "uint16",
                                                  "int32", "uint32", "float32", "float64"};
  const auto is_type = [&](const std::string& t) {
    return std::find(kTypes.begin(), kTypes.end(), t) != kTypes.end();
  };
  std::size_t consumed = line.size();
  int number = 1;
  bool format = false;
  std::string element;
  std::vector<std::string> vertex;  // the vertex element's scalar properties, in order
  while (std::getline(in, line)) {
    consumed += line.size() + 1;
    ++number;
    if (consumed > kMaxHeaderBytes) break;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto where = path + ":" + std::to_string(number) + ": ";
    const auto t = split(line);
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 ||
          (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian")) {
        throw InvalidInput(where + "'" + line +
                           "' is not 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      format = true;
    } else if (t[0] == "element") {
      if (t.size() != 3) throw InvalidInput(where + "'" + line + "' is not 'element NAME COUNT'");
      parse_count(path, number, "element " + t[1], t[2]);
      element = t[1];
    } else if (t[0] == "property") {
      if (element.empty()) throw InvalidInput(where + "property before any element");
      const bool list = t.size() == 5 && t[1] == "list" && is_type(t[2]) && is_type(t[3]);
      if (!list && !(t.size() == 3 && is_type(t[1]))) {
        throw InvalidInput(where + "'" + line +
                           "' is not 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      if (element == "vertex" && !list) vertex.push_back(t[2]);
    } else if (t[0] == "end_header") {
      if (!format) throw InvalidInput(path + ": PLY header has no format line");
      // Colours as PCL reads them: red, green, blue in that order, side by side (alpha may follow).
      const auto at = [&](const char* name) {
        return std::find(vertex.begin(), vertex.end(), name) - vertex.begin();
      };
      const auto n = static_cast<std::ptrdiff_t>(vertex.size());
      const auto r = at("red"), g = at("green"), b = at("blue");
      if ((r < n || g < n || b < n) && !(r < n && g == r + 1 && b == r + 2)) {
        throw InvalidInput(path + ": vertex colour properties must be red, green, blue in that order");
      }
      if (at("x") == n || at("y") == n || at("z") == n) {
        throw InvalidInput(path + ": the vertex element has no x, y and z properties");
      }
      return;
    } else {
      throw InvalidInput(where + "'" + line + "' is not a PLY header line");
    }
  }
  throw InvalidInput(path + ": PLY header has no end_header line");
}

}  // namespace afford::scene_source
