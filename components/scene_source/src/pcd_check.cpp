#include "pcd_check.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "afford/common/error.hpp"

namespace afford::scene_source {
namespace {

// A header is a few hundred bytes; anything longer without DATA is not a PCD file.
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  std::string t;
  while (in >> t) tokens.push_back(t);
  return tokens;
}

std::uint64_t parse_count(const std::string& path, int line, const std::string& key, const std::string& value) {
  std::uint64_t v = 0;
  if (value.empty() || value.size() > 12 || !std::all_of(value.begin(), value.end(), ::isdigit)) {
    throw InvalidInput(path + ":" + std::to_string(line) + ": " + key + " '" + value +
                       "' is not a non-negative integer");
  }
  v = std::stoull(value);
  return v;
}

}  // namespace

void check_pcd_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open file for reading");
  const std::uint64_t file_size = std::filesystem::file_size(path);
  std::map<std::string, std::vector<std::string>> header;
  std::map<std::string, int> header_line;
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
    if (consumed > kMaxHeaderBytes) throw InvalidInput(path + ": not a PCD file: no DATA line in the first 64 KiB");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto tokens = split(line);
    if (tokens.empty()) continue;
    const std::string key = tokens[0];
    static const char* const known[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT",
                                        "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) == std::end(known)) {
      throw InvalidInput(path + ":" + std::to_string(line_number) + ": not a PCD header line: '" +
                         line.substr(0, 60) + "'");
    }
    tokens.erase(tokens.begin());
    // Value counts PCL's reader takes on trust: it crashed (null dereference) on a header whose
    // WIDTH line ran into HEIGHT through a lone '\r' and whose VIEWPOINT had 4 values (found by
    // fuzz_pcd).
    const bool single = key == "VERSION" || key == "WIDTH" || key == "HEIGHT" || key == "POINTS" || key == "DATA";
    if ((single && tokens.size() != 1) || (key == "VIEWPOINT" && tokens.size() != 7)) {
      throw InvalidInput(path + ":" + std::to_string(line_number) + ": " + key + " has " + std::to_string(tokens.size()) +
                         " values (expected " + (single ? "1" : "7: tx ty tz qw qx qy qz") + ")");
    }
    header[key == "COLUMNS" ? "FIELDS" : key] = tokens;
    header_line[key == "COLUMNS" ? "FIELDS" : key] = line_number;
    if (key == "DATA") break;
  }
  auto require = [&](const char* key) -> const std::vector<std::string>& {
    auto it = header.find(key);
    if (it == header.end() || it->second.empty()) {
      throw InvalidInput(path + ": PCD header has no " + std::string(key) + " line");
    }
    return it->second;
  };
  const auto& fields = require("FIELDS");
  const auto& sizes = require("SIZE");
  const auto& types = require("TYPE");
  std::vector<std::string> counts(fields.size(), "1");
  if (header.count("COUNT")) counts = header["COUNT"];
  const auto& data = require("DATA");
  for (const auto& [key, values] : std::map<std::string, const std::vector<std::string>*>{
           {"SIZE", &sizes}, {"TYPE", &types}, {"COUNT", &counts}}) {
    if (values->size() != fields.size()) {
      throw InvalidInput(path + ":" + std::to_string(header_line[key]) + ": " + key + " has " +
                         std::to_string(values->size()) + " entries for " + std::to_string(fields.size()) +
                         " FIELDS");
    }
  }
  std::uint64_t point_size = 0, values_per_point = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& size = sizes[i];
    const std::string& type = types[i];
    if (size != "1" && size != "2" && size != "4" && size != "8") {
      throw InvalidInput(path + ":" + std::to_string(header_line["SIZE"]) + ": field '" + fields[i] +
                         "' has SIZE " + size + " (expected 1, 2, 4 or 8)");
    }
    if (type != "I" && type != "U" && type != "F") {
      throw InvalidInput(path + ":" + std::to_string(header_line["TYPE"]) + ": field '" + fields[i] +
                         "' has TYPE " + type + " (expected I, U or F)");
    }
    if (type == "F" && size != "4" && size != "8") {
      throw InvalidInput(path + ":" + std::to_string(header_line["TYPE"]) + ": field '" + fields[i] +
                         "' is F with SIZE " + size);
    }
    const std::uint64_t count = parse_count(path, header_line["COUNT"], "COUNT", counts[i]);
    if (count == 0) throw InvalidInput(path + ": field '" + fields[i] + "' has COUNT 0");
    point_size += count * std::stoull(size);
    values_per_point += count;
  }
  const std::uint64_t width = parse_count(path, header_line["WIDTH"], "WIDTH", require("WIDTH")[0]);
  const std::uint64_t height =
      header.count("HEIGHT") ? parse_count(path, header_line["HEIGHT"], "HEIGHT", require("HEIGHT")[0]) : 1;
  const std::uint64_t points =
      header.count("POINTS") ? parse_count(path, header_line["POINTS"], "POINTS", require("POINTS")[0]) : width * height;
  if (width * height != points) {
    throw InvalidInput(path + ": WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height) +
                       " != POINTS " + std::to_string(points));
  }
  const std::uint64_t data_start = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t remaining = file_size >= data_start ? file_size - data_start : 0;
  const std::string& kind = data[0];
  if (kind == "binary") {
    if (remaining < points * point_size) {
      throw InvalidInput(path + ": truncated: binary data holds " + std::to_string(remaining) + " bytes, " +
                         std::to_string(points) + " points x " + std::to_string(point_size) + " bytes need " +
                         std::to_string(points * point_size));
    }
  } else if (kind == "binary_compressed") {
    std::uint32_t sizes_header[2] = {0, 0};
    if (remaining < 8 || !in.read(reinterpret_cast<char*>(sizes_header), 8)) {
      throw InvalidInput(path + ": truncated: binary_compressed data has no size header");
    }
    if (sizes_header[1] != points * point_size) {
      throw InvalidInput(path + ": binary_compressed uncompressed size " + std::to_string(sizes_header[1]) +
                         " != POINTS x point size = " + std::to_string(points * point_size));
    }
    if (remaining - 8 < sizes_header[0]) {
      throw InvalidInput(path + ": truncated: binary_compressed data holds " + std::to_string(remaining - 8) +
                         " bytes of " + std::to_string(sizes_header[0]) + " compressed");
    }
  } else if (kind == "ascii") {
    std::uint64_t rows = 0;
    int data_line = line_number;
    while (std::getline(in, line)) {
      ++data_line;
      if (split(line).empty()) continue;
      const std::size_t n = split(line).size();
      if (n != values_per_point) {
        throw InvalidInput(path + ":" + std::to_string(data_line) + ": " + std::to_string(n) + " values, the header declares " +
                           std::to_string(values_per_point) + " per point");
      }
      ++rows;
    }
    if (rows < points) {
      throw InvalidInput(path + ": truncated: " + std::to_string(rows) + " of " + std::to_string(points) + " ascii points");
    }
  } else {
    throw InvalidInput(path + ":" + std::to_string(header_line["DATA"]) + ": DATA '" + kind +
                       "' is not ascii, binary or binary_compressed");
  }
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
  static const std::vector<std::string> kTypes = {"char",  "uchar",  "short",  "ushort", "int",   "uint",
                                                  "float", "double", "int8",   "uint8",  "int16", "uint16",
                                                  "int32", "uint32", "float32", "float64"};
  const auto is_type = [&](const std::string& t) { return std::find(kTypes.begin(), kTypes.end(), t) != kTypes.end(); };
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
      if (t.size() != 3 || (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian")) {
        throw InvalidInput(where + "'" + line + "' is not 'format ascii|binary_little_endian|binary_big_endian 1.0'");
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
        throw InvalidInput(where + "'" + line + "' is not 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      if (element == "vertex" && !list) vertex.push_back(t[2]);
    } else if (t[0] == "end_header") {
      if (!format) throw InvalidInput(path + ": PLY header has no format line");
      // Colours as PCL reads them: red, green, blue in that order, side by side (alpha may follow).
      const auto at = [&](const char* name) { return std::find(vertex.begin(), vertex.end(), name) - vertex.begin(); };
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
