#include "afford/scene_source/readers.hpp"

#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "cloud_files.hpp"

namespace afford::scene_source {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void require_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InvalidInput(path + ": no such file");
  }
  if (std::filesystem::file_size(path, ec) == 0) throw InvalidInput(path + ": file is empty");
}

template <class T>
void zero_points_to_nan(cloud::CloudMessage& m, const cloud::FieldDescription& fx,
                        const cloud::FieldDescription& fy, const cloud::FieldDescription& fz) {
  const T nan = std::numeric_limits<T>::quiet_NaN();
  bool any = false;
  for (std::uint32_t row = 0; row < m.height; ++row) {
    for (std::uint32_t col = 0; col < m.width; ++col) {
      std::uint8_t* p = m.data.data() + std::size_t(row) * m.row_step + std::size_t(col) * m.point_step;
      T x, y, z;
      std::memcpy(&x, p + fx.offset, sizeof(T));
      std::memcpy(&y, p + fy.offset, sizeof(T));
      std::memcpy(&z, p + fz.offset, sizeof(T));
      if (x == 0 && y == 0 && z == 0) {
        std::memcpy(p + fx.offset, &nan, sizeof(T));
        std::memcpy(p + fy.offset, &nan, sizeof(T));
        std::memcpy(p + fz.offset, &nan, sizeof(T));
        any = true;
      }
    }
  }
  if (any) m.is_dense = false;
}

}  // namespace

cloud::CloudMessage read_cloud_file(const std::string& path, geometry::Pose3* viewpoint) {
  require_file(path);
  const std::string ext = lower_extension(path);
  cloud::CloudMessage m;
  if (viewpoint != nullptr) *viewpoint = geometry::Pose3::identity();
  if (ext == ".pcd") {
    m = read_pcd_file(path, viewpoint);
  } else if (ext == ".ply") {
    check_ply_file(path);
    pcl::PCLPointCloud2 pcl_cloud;
    if (pcl::io::loadPLYFile(path, pcl_cloud) < 0) {
      throw InvalidInput(path + ": cannot parse ply file (truncated or malformed; PCL's message is above)");
    }
    m = cloud::from_pcl(pcl_cloud);
  } else {
    throw InvalidInput(path + ": unknown cloud file extension '" + ext + "' (expected .pcd or .ply)");
  }
  try {
    cloud::validate(m);
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
  const auto* fx = m.find_field("x");
  const auto* fy = m.find_field("y");
  const auto* fz = m.find_field("z");
  if (fx->datatype == std::uint8_t(cloud::Datatype::Float32) && fy->datatype == fx->datatype &&
      fz->datatype == fx->datatype) {
    zero_points_to_nan<float>(m, *fx, *fy, *fz);
  } else if (fx->datatype == std::uint8_t(cloud::Datatype::Float64) && fy->datatype == fx->datatype &&
             fz->datatype == fx->datatype) {
    zero_points_to_nan<double>(m, *fx, *fy, *fz);
  }
  if (m.frame_id.empty()) m.frame_id = "camera_optical";
  return m;
}

namespace {

// A 16-bit single-channel depth image, its bytes swapped when asked or (Kinect disparity, auto)
// when they are the wrong way round.
cv::Mat read_raw_depth(const std::string& path, const DepthEncoding& encoding) {
  cv::Mat raw;
  try {
    raw = cv::imread(path, cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    // OpenCV's decoders throw on some malformed headers (found by fuzz_depth_image).
    throw InvalidInput(path + ": cannot decode image: " + e.what());
  }
  if (raw.empty()) throw InvalidInput(path + ": cannot decode image (truncated or not an image)");
  if (raw.type() != CV_16UC1) {
    throw InvalidInput(path + ": expected a 16-bit single-channel depth image, got OpenCV type " +
                       std::to_string(raw.type()) + " (" + std::to_string(raw.elemSize1() * 8) + "-bit, " +
                       std::to_string(raw.channels()) + " channels)");
  }
  bool swap = encoding.swap_bytes == "true";
  if (encoding.swap_bytes == "auto" && encoding.kind == "kinect_disparity") {
    // Kinect v1 raw disparity is 11 bits: values above 2047 mean the bytes are the wrong way round.
    constexpr std::uint16_t kMaxKinectRaw = 2047;
    std::uint16_t max_as_read = 0, max_swapped = 0;
    for (int v = 0; v < raw.rows; ++v) {
      for (int u = 0; u < raw.cols; ++u) {
        const std::uint16_t value = raw.at<std::uint16_t>(v, u);
        max_as_read = std::max(max_as_read, value);
        max_swapped = std::max<std::uint16_t>(max_swapped, std::uint16_t((value >> 8) | (value << 8)));
      }
    }
    swap = max_as_read > kMaxKinectRaw && max_swapped <= kMaxKinectRaw;
  }
  if (swap) {
    for (int v = 0; v < raw.rows; ++v) {
      auto* row = raw.ptr<std::uint16_t>(v);
      for (int u = 0; u < raw.cols; ++u) row[u] = std::uint16_t((row[u] >> 8) | (row[u] << 8));
    }
  }
  return raw;
}

// The colour image of the same size as the depth image, or none without a path.
cv::Mat read_colour(const std::string& color_path, const cv::Mat& raw, const std::string& path) {
  cv::Mat color;
  if (color_path.empty()) return color;
  require_file(color_path);
  try {
    color = cv::imread(color_path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InvalidInput(color_path + ": cannot decode colour image: " + e.what());
  }
  if (color.empty()) throw InvalidInput(color_path + ": cannot decode colour image");
  if (color.rows != raw.rows || color.cols != raw.cols) {
    throw InvalidInput(color_path + ": colour image is " + std::to_string(color.cols) + "x" +
                       std::to_string(color.rows) + ", depth image " + path + " is " +
                       std::to_string(raw.cols) + "x" + std::to_string(raw.rows));
  }
  return color;
}

// The depth [m] of a raw value; 0 (no measurement) for a zero depth or a disparity out of range.
double depth_of(double value, const DepthEncoding& encoding, bool disparity) {
  if (disparity) {
    return value < encoding.disparity_max_valid
               ? encoding.disparity_numerator / (encoding.disparity_offset - value)
               : 0.0;
  }
  return value == 0.0 ? 0.0 : value * encoding.scale;
}

}  // namespace

cloud::CloudMessage read_depth_image(const std::string& path, const Intrinsics& intrinsics,
                                     const DepthEncoding& encoding, const std::string& color_path) {
  require_file(path);
  if (!(intrinsics.fx > 0 && intrinsics.fy > 0)) {
    throw InvalidInput(path + ": intrinsics fx = " + std::to_string(intrinsics.fx) +
                       ", fy = " + std::to_string(intrinsics.fy) + " must be positive");
  }
  if (encoding.kind != "scale" && encoding.kind != "kinect_disparity") {
    throw InvalidInput(path + ": depth encoding kind '" + encoding.kind +
                       "' is not one of scale, kinect_disparity");
  }
  if (encoding.swap_bytes != "auto" && encoding.swap_bytes != "true" && encoding.swap_bytes != "false") {
    throw InvalidInput(path + ": swap_bytes '" + encoding.swap_bytes + "' is not one of auto, true, false");
  }
  const cv::Mat raw = read_raw_depth(path, encoding);
  const cv::Mat color = read_colour(color_path, raw, path);
  cloud::Cloud cloud;
  cloud.frame_id = "camera_optical";
  cloud.has_color = !color.empty();
  cloud.points.resize(std::size_t(raw.rows) * raw.cols);
  cloud.points.width = static_cast<std::uint32_t>(raw.cols);
  cloud.points.height = static_cast<std::uint32_t>(raw.rows);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const bool disparity = encoding.kind == "kinect_disparity";
  for (int v = 0; v < raw.rows; ++v) {
    const std::uint16_t* row = raw.ptr<std::uint16_t>(v);
    for (int u = 0; u < raw.cols; ++u) {
      auto& p = cloud.points[std::size_t(v) * raw.cols + u];  // at(u, v) refuses a single row
      const double z = depth_of(row[u], encoding, disparity);
      if (z >= encoding.min_depth && z <= encoding.max_depth) {
        p.x = static_cast<float>((u - intrinsics.cx) * z / intrinsics.fx);
        p.y = static_cast<float>((v - intrinsics.cy) * z / intrinsics.fy);
        p.z = static_cast<float>(z);
      } else {
        p.x = p.y = p.z = nan;
      }
      if (cloud.has_color) {
        const cv::Vec3b bgr = color.at<cv::Vec3b>(v, u);
        p.r = bgr[2];
        p.g = bgr[1];
        p.b = bgr[0];
        p.a = 255;
      }
    }
  }
  return cloud::encode(cloud);
}

namespace {
double xml_number(const std::string& path, const std::string& text, const std::string& section,
                  const std::string& tag) {
  const auto begin = text.find("<" + section + ">");
  const auto end = text.find("</" + section + ">");
  if (begin == std::string::npos || end == std::string::npos) {
    throw InvalidInput(path + ": no <" + section + "> element");
  }
  const std::string body = text.substr(begin, end - begin);
  const std::regex pattern("<" + tag + ">\\s*([-+0-9.eE]+)\\s*</" + tag + ">");
  std::smatch match;
  if (!std::regex_search(body, match, pattern)) {
    throw InvalidInput(path + ": <" + section + "> has no numeric <" + tag + ">");
  }
  return std::stod(match[1]);
}
}  // namespace

Intrinsics read_grabber_intrinsics(const std::string& path) {
  const std::string text = config::read_text_file(path);
  Intrinsics k;
  k.fx = xml_number(path, text, "depth", "focal_length_x");
  k.fy = xml_number(path, text, "depth", "focal_length_y");
  k.cx = xml_number(path, text, "depth", "principal_point_x");
  k.cy = xml_number(path, text, "depth", "principal_point_y");
  return k;
}

double read_grabber_depth_scale(const std::string& path) {
  return xml_number(path, config::read_text_file(path), "depth", "z_multiplication_factor");
}

Eigen::Vector3d read_imu_acceleration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path + ": cannot open file for reading");
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.rfind("Euler", 0) == 0) {
      header_seen = true;
      continue;
    }
    if (!header_seen || line.empty() || line[0] == '[') continue;
    std::stringstream fields(line);
    std::vector<double> values;
    std::string item;
    while (std::getline(fields, item, ',')) {
      if (item.empty()) continue;
      try {
        values.push_back(std::stod(item));
      } catch (const std::exception&) {
        throw InvalidInput(path + ":" + std::to_string(line_number) + ": '" + item + "' is not a number");
      }
    }
    if (values.size() < 6) {
      throw InvalidInput(path + ":" + std::to_string(line_number) + ": expected at least 6 values " +
                         "(Euler[0-2], Acc[0-2]), got " + std::to_string(values.size()));
    }
    // Accelerometer in milli-g: the magnitude at rest is about 1000.
    constexpr double kMilliG = 9.80665e-3;
    return Eigen::Vector3d(values[3], values[4], values[5]) * kMilliG;
  }
  throw InvalidInput(path + ": no data line after the 'Euler[0-2],Acc[0-2],...' header");
}

}  // namespace afford::scene_source
