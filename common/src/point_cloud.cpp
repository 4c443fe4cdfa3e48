#include "afford/common/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "afford/common/error.hpp"

namespace afford::cloud {
namespace {

double read_scalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (static_cast<Datatype>(datatype)) {
    case Datatype::Int8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case Datatype::Uint8:
      return *p;
    case Datatype::Int16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Datatype::Uint16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Datatype::Int32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Datatype::Uint32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Datatype::Float32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Datatype::Float64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  AFFORD_DEMAND(false && "datatype checked by validate()");
  return 0.0;
}

void write_scalar(std::uint8_t* p, std::uint8_t datatype, double value) {
  switch (static_cast<Datatype>(datatype)) {
    case Datatype::Int8: {
      auto v = static_cast<std::int8_t>(value);
      std::memcpy(p, &v, 1);
      return;
    }
    case Datatype::Uint8: {
      auto v = static_cast<std::uint8_t>(value);
      std::memcpy(p, &v, 1);
      return;
    }
    case Datatype::Int16: {
      auto v = static_cast<std::int16_t>(value);
      std::memcpy(p, &v, 2);
      return;
    }
    case Datatype::Uint16: {
      auto v = static_cast<std::uint16_t>(value);
      std::memcpy(p, &v, 2);
      return;
    }
    case Datatype::Int32: {
      auto v = static_cast<std::int32_t>(value);
      std::memcpy(p, &v, 4);
      return;
    }
    case Datatype::Uint32: {
      auto v = static_cast<std::uint32_t>(value);
      std::memcpy(p, &v, 4);
      return;
    }
    case Datatype::Float32: {
      auto v = static_cast<float>(value);
      std::memcpy(p, &v, 4);
      return;
    }
    case Datatype::Float64: {
      std::memcpy(p, &value, 8);
      return;
    }
  }
  AFFORD_DEMAND(false && "datatype checked by the caller");
}

bool is_color_field(const std::string& name) { return name == "rgb" || name == "rgba"; }

}  // namespace

const ExtraChannel* Cloud::find_extra(const std::string& name) const {
  for (const auto& extra : extras) {
    if (extra.name == name) return &extra;
  }
  return nullptr;
}

std::size_t Cloud::finite_count() const {
  std::size_t n = 0;
  for (const auto& p : points.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ++n;
  }
  return n;
}

std::size_t invalidate_beyond(Cloud& cloud, float max_abs) {
  std::size_t n = 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : cloud.points.points) {
    if (std::abs(p.x) > max_abs || std::abs(p.y) > max_abs || std::abs(p.z) > max_abs) {
      p.x = p.y = p.z = nan;
      ++n;
    }
  }
  if (n > 0) cloud.points.is_dense = false;
  return n;
}

void decode(const CloudMessage& m, Cloud& out) {
  validate(m);
  const FieldDescription* fx = m.find_field("x");
  const FieldDescription* fy = m.find_field("y");
  const FieldDescription* fz = m.find_field("z");
  const FieldDescription* fc = m.find_field("rgba");
  if (fc == nullptr) fc = m.find_field("rgb");
  if (fc != nullptr && fc->datatype != std::uint8_t(Datatype::Float32) &&
      fc->datatype != std::uint8_t(Datatype::Uint32)) {
    throw InvalidInput("PointCloud2: colour field '" + fc->name + "' has datatype " +
                       datatype_name(fc->datatype) + "; expected FLOAT32 or UINT32");
  }

  const std::size_t n = m.point_count();
  out.frame_id = m.frame_id;
  out.stamp_sec = m.stamp_sec;
  out.stamp_nanosec = m.stamp_nanosec;
  out.has_color = fc != nullptr;
  out.points.resize(n);  // keeps capacity when n shrinks or stays
  out.points.width = m.width;
  out.points.height = m.height;
  out.points.is_dense = m.is_dense;

  // Extra channels, in field order, reusing the vectors of a previous decode.
  std::vector<const FieldDescription*> extra_fields;
  for (const auto& field : m.fields) {
    if (field.name == "x" || field.name == "y" || field.name == "z" || &field == fc) continue;
    if (is_color_field(field.name)) continue;  // the other of rgb/rgba: one colour is enough
    extra_fields.push_back(&field);
  }
  out.extras.resize(extra_fields.size());
  for (std::size_t e = 0; e < extra_fields.size(); ++e) {
    out.extras[e].name = extra_fields[e]->name;
    out.extras[e].datatype = extra_fields[e]->datatype;
    out.extras[e].count = extra_fields[e]->count;
    out.extras[e].values.resize(n * extra_fields[e]->count);
  }

  // The common case (every camera driver we know): FLOAT32 coordinates, copied without conversion.
  const bool float32_xyz = fx->datatype == std::uint8_t(Datatype::Float32) && fy->datatype == fx->datatype &&
                           fz->datatype == fx->datatype;
  bool dense = true;
  for (std::uint32_t row = 0; row < m.height; ++row) {
    const std::uint8_t* row_data = m.data.data() + std::size_t(row) * m.row_step;
    for (std::uint32_t col = 0; col < m.width; ++col) {
      const std::size_t i = std::size_t(row) * m.width + col;
      const std::uint8_t* p = row_data + std::size_t(col) * m.point_step;
      auto& point = out.points.points[i];
      if (float32_xyz) {
        std::memcpy(&point.x, p + fx->offset, 4);
        std::memcpy(&point.y, p + fy->offset, 4);
        std::memcpy(&point.z, p + fz->offset, 4);
      } else {
        point.x = static_cast<float>(read_scalar(p + fx->offset, fx->datatype));
        point.y = static_cast<float>(read_scalar(p + fy->offset, fy->datatype));
        point.z = static_cast<float>(read_scalar(p + fz->offset, fz->datatype));
      }
      if (!(std::isfinite(point.x) && std::isfinite(point.y) && std::isfinite(point.z))) {
        dense = false;
      }
      if (fc != nullptr) {
        std::uint32_t rgba;
        std::memcpy(&rgba, p + fc->offset, 4);  // FLOAT32 and UINT32 carry the same packed bits
        point.rgba = rgba;
        if (fc->name == "rgb") point.a = 255;  // rgb leaves alpha undefined
      } else {
        point.rgba = 0xFFFFFFFFu;
      }
      for (std::size_t e = 0; e < extra_fields.size(); ++e) {
        const FieldDescription& f = *extra_fields[e];
        const std::size_t size = datatype_size(f.datatype);
        for (std::uint32_t k = 0; k < f.count; ++k) {
          out.extras[e].values[i * f.count + k] = read_scalar(p + f.offset + k * size, f.datatype);
        }
      }
    }
  }
  // Trust what we saw over the header's claim (the Kinect v2 stairs files claim dense wrongly).
  out.points.is_dense = dense;
}

Cloud decode(const CloudMessage& message) {
  Cloud cloud;
  decode(message, cloud);
  return cloud;
}

void encode(const Cloud& cloud, CloudMessage& out) {
  const std::size_t n = cloud.points.size();
  out.frame_id = cloud.frame_id;
  out.stamp_sec = cloud.stamp_sec;
  out.stamp_nanosec = cloud.stamp_nanosec;
  out.height = cloud.points.height;
  out.width = cloud.points.width;
  if (std::size_t(out.height) * out.width != n) {
    // An unorganized cloud whose width was not kept in step with its size.
    out.height = 1;
    out.width = static_cast<std::uint32_t>(n);
  }
  out.is_bigendian = false;
  out.fields.clear();
  std::uint32_t offset = 0;
  auto add_field = [&](const std::string& name, Datatype type, std::uint32_t count) {
    const std::uint32_t size = static_cast<std::uint32_t>(datatype_size(std::uint8_t(type)));
    offset = (offset + size - 1) / size * size;  // natural alignment
    out.fields.push_back({name, offset, std::uint8_t(type), count});
    offset += size * count;
  };
  add_field("x", Datatype::Float32, 1);
  add_field("y", Datatype::Float32, 1);
  add_field("z", Datatype::Float32, 1);
  if (cloud.has_color) add_field("rgb", Datatype::Float32, 1);
  for (const auto& extra : cloud.extras) {
    if (datatype_size(extra.datatype) == 0 || extra.values.size() != n * extra.count) {
      throw InvalidInput("encode: extra channel '" + extra.name + "' has datatype " +
                         std::to_string(extra.datatype) + " and " + std::to_string(extra.values.size()) +
                         " values for " + std::to_string(n) + " points x count " +
                         std::to_string(extra.count));
    }
    add_field(extra.name, static_cast<Datatype>(extra.datatype), extra.count);
  }
  out.point_step = (offset + 3) / 4 * 4;
  out.row_step = out.point_step * out.width;
  out.data.resize(std::size_t(out.row_step) * out.height);
  out.is_dense = true;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& point = cloud.points.points[i];
    std::uint8_t* p = out.data.data() + i * out.point_step;
    std::memcpy(p + 0, &point.x, 4);
    std::memcpy(p + 4, &point.y, 4);
    std::memcpy(p + 8, &point.z, 4);
    if (!(std::isfinite(point.x) && std::isfinite(point.y) && std::isfinite(point.z))) {
      out.is_dense = false;
    }
    std::size_t field_index = 3;
    if (cloud.has_color) {
      const std::uint32_t rgba = point.rgba;
      std::memcpy(p + out.fields[field_index].offset, &rgba, 4);
      ++field_index;
    }
    for (const auto& extra : cloud.extras) {
      const FieldDescription& f = out.fields[field_index++];
      const std::size_t size = datatype_size(f.datatype);
      for (std::uint32_t k = 0; k < f.count; ++k) {
        write_scalar(p + f.offset + k * size, f.datatype, extra.values[i * f.count + k]);
      }
    }
  }
}

CloudMessage encode(const Cloud& cloud) {
  CloudMessage message;
  encode(cloud, message);
  return message;
}

CloudMessage from_pcl(const pcl::PCLPointCloud2& in) {
  CloudMessage m;
  m.stamp_sec = static_cast<std::int32_t>(in.header.stamp / 1000000);  // PCL stamps are in µs
  m.stamp_nanosec = static_cast<std::uint32_t>(in.header.stamp % 1000000) * 1000;
  m.frame_id = in.header.frame_id;
  m.height = in.height;
  m.width = in.width;
  for (const auto& f : in.fields) m.fields.push_back({f.name, f.offset, f.datatype, f.count});
  m.is_bigendian = in.is_bigendian != 0;
  m.point_step = in.point_step;
  m.row_step = in.row_step;
  m.data = in.data;
  m.is_dense = in.is_dense != 0;
  return m;
}

}  // namespace afford::cloud

namespace afford::cloud {

std::string OrganizeResult::describe() const {
  char text[200];
  if (!refused.empty()) {
    std::snprintf(text, sizeof(text),
                  "unorganized cloud of %zu points that cannot be organized as a depth image: ", points);
    return text + refused;
  }
  std::snprintf(
      text, sizeof(text),
      "unorganized cloud of %zu points organized as a %ux%u depth image from its origin (focal %.0f px; %zu "
      "points behind nearer ones dropped)",
      points, width, height, focal, hidden);
  return text;
}

namespace {

// The depth image an unorganized cloud is organized into: its corner (u0, v0) in image-plane
// coordinates (x / z, y / z), the pitch of a pixel there, and its size.
struct ImageGrid {
  double u0 = 0, v0 = 0, pitch = 1;
  std::uint32_t width = 0, height = 0;
};

// The image-plane bounds (1st to 99th percentile of the points' coordinates) and a pitch that
// gives about one point per pixel over the share of the field of view the points cover (at most
// max_pixels). An empty `refused` when the points span a usable image.
ImageGrid choose_grid(const std::vector<float>& u, const std::vector<float>& v, std::size_t max_pixels,
                      std::string& refused) {
  const auto bounds = [](std::vector<float> values) {
    const auto at = [&](double q) {
      const auto k = values.begin() + std::ptrdiff_t(q * double(values.size() - 1));
      std::nth_element(values.begin(), k, values.end());
      return double(*k);
    };
    return std::pair<double, double>(at(0.01), at(0.99));
  };
  ImageGrid g;
  const auto [u0, u1] = bounds(u);
  const auto [v0, v1] = bounds(v);
  g.u0 = u0, g.v0 = v0;
  const double du = u1 - u0, dv = v1 - v0;
  if (!(du > 1e-6 && dv > 1e-6) || du > 20.0 || dv > 20.0) {
    refused = "its points span no usable field of view from the origin";
    return g;
  }
  constexpr int kGrid = 128;
  std::vector<std::uint8_t> occupied(kGrid * kGrid, 0);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const int gx = int((u[i] - u0) / du * kGrid), gy = int((v[i] - v0) / dv * kGrid);
    if (gx < 0 || gy < 0 || gx >= kGrid || gy >= kGrid) continue;
    occupied[std::size_t(gy) * kGrid + std::size_t(gx)] = 1;
    ++inside;
  }
  std::size_t cells = 0;
  for (auto o : occupied) cells += o;
  const double area = du * dv * double(cells) / double(kGrid * kGrid);
  g.pitch = 1.15 * std::sqrt(area / double(std::max<std::size_t>(inside, 1)));
  if ((du / g.pitch) * (dv / g.pitch) > double(max_pixels)) g.pitch = std::sqrt(du * dv / double(max_pixels));
  g.width = std::uint32_t(std::ceil(du / g.pitch));
  g.height = std::uint32_t(std::ceil(dv / g.pitch));
  if (g.width < 16 || g.height < 16) {
    refused = "its points would make a depth image of only " + std::to_string(g.width) + "x" +
              std::to_string(g.height) + " pixels";
  }
  return g;
}

// Each point into its pixel, the nearest of those that share one kept; extra channels (labels,
// intensities) follow their points, an empty pixel holding 0.
void project(const Cloud& in, const ImageGrid& g, Cloud& out, OrganizeResult& result) {
  out.frame_id = in.frame_id;
  out.stamp_sec = in.stamp_sec;
  out.stamp_nanosec = in.stamp_nanosec;
  out.has_color = in.has_color;
  out.extras.clear();
  std::vector<const ExtraChannel*> sources;  // the input channel of each out.extras
  for (const auto& e : in.extras) {
    if (e.values.size() != in.points.size() * e.count) continue;
    out.extras.push_back(
        {e.name, e.datatype, e.count, std::vector<double>(std::size_t(g.width) * g.height * e.count, 0.0)});
    sources.push_back(&e);
  }
  pcl::PointXYZRGBA invalid;
  invalid.x = invalid.y = invalid.z = std::numeric_limits<float>::quiet_NaN();
  invalid.rgba = 0xffffffffu;
  out.points.width = g.width;
  out.points.height = g.height;
  out.points.is_dense = false;
  out.points.points.assign(std::size_t(g.width) * g.height, invalid);
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const auto& p = in.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 1e-3f) continue;
    const double px = (p.x / p.z - g.u0) / g.pitch, py = (p.y / p.z - g.v0) / g.pitch;
    if (px < 0 || py < 0 || px >= g.width || py >= g.height) continue;
    const std::size_t pixel = std::size_t(py) * g.width + std::size_t(px);
    auto& slot = out.points.points[pixel];
    if (std::isfinite(slot.z)) {
      ++result.hidden;
      if (slot.z <= p.z) continue;
    } else {
      ++result.kept;
    }
    slot = p;
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const std::uint32_t n = sources[k]->count;
      for (std::uint32_t c = 0; c < n; ++c)
        out.extras[k].values[pixel * n + c] = sources[k]->values[i * n + c];
    }
  }
}

}  // namespace

OrganizeResult organize(const Cloud& in, Cloud& out, std::size_t max_pixels) {
  OrganizeResult result;
  result.points = in.points.size();
  // Image-plane coordinates of the points in front of the origin.
  std::vector<float> u, v;
  std::size_t finite = 0;
  for (const auto& p : in.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    ++finite;
    if (p.z <= 1e-3f) continue;
    u.push_back(p.x / p.z);
    v.push_back(p.y / p.z);
  }
  if (finite == 0) {
    result.refused = "no finite points";
    return result;
  }
  if (u.size() < 1000 || u.size() * 10 < finite * 9) {
    result.refused =
        std::to_string(finite - u.size()) + " of its " + std::to_string(finite) +
        " points are not in front of its frame (z > 0): organizing an unorganized cloud needs it in "
        "the camera's optical frame, seen from one place (not a 360-degree scan or a merged map)";
    return result;
  }
  const ImageGrid grid = choose_grid(u, v, max_pixels, result.refused);
  if (!result.refused.empty()) return result;
  result.focal = 1.0 / grid.pitch;
  result.width = grid.width;
  result.height = grid.height;
  project(in, grid, out, result);
  return result;
}

}  // namespace afford::cloud
