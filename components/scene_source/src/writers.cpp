#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/scene_source/readers.hpp"

namespace afford::scene_source {
namespace {

// PCD's TYPE letter of a PointField datatype (PCL's pcd_io convention).
char pcd_type(std::uint8_t datatype) {
  switch (static_cast<cloud::Datatype>(datatype)) {
    case cloud::Datatype::Float32:
    case cloud::Datatype::Float64:
      return 'F';
    case cloud::Datatype::Uint8:
    case cloud::Datatype::Uint16:
    case cloud::Datatype::Uint32:
      return 'U';
    default:
      return 'I';
  }
}

}  // namespace

void write_pcd_file(const cloud::CloudMessage& cloud, const geometry::Pose3& X_WC, const std::string& path) {
  cloud::validate(cloud);
  // The fields in offset order, with one-byte "_" padding fields (PCL's convention) covering the
  // gaps, so that one PCD point is exactly one PointCloud2 point of point_step bytes.
  std::vector<cloud::FieldDescription> fields = cloud.fields;
  std::sort(fields.begin(), fields.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  std::ostringstream names, sizes, types, counts;
  std::uint32_t at = 0;
  const auto add = [&](const std::string& name, std::size_t size, char type, std::uint32_t count) {
    names << ' ' << name, sizes << ' ' << size, types << ' ' << type, counts << ' ' << count;
  };
  for (const auto& f : fields) {
    if (f.offset > at) add("_", 1, 'U', f.offset - at);
    const std::size_t size = cloud::datatype_size(f.datatype);
    add(f.name, size, pcd_type(f.datatype), f.count);
    at = f.offset + static_cast<std::uint32_t>(size * f.count);
  }
  if (cloud.point_step > at) add("_", 1, 'U', cloud.point_step - at);

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InvalidInput(path + ": cannot open for writing");
  const Eigen::Quaterniond q = X_WC.rotation();
  const Eigen::Vector3d t = X_WC.translation();
  char viewpoint[256];
  std::snprintf(viewpoint, sizeof(viewpoint), "%.9g %.9g %.9g %.9g %.9g %.9g %.9g", t.x(), t.y(), t.z(),
                q.w(), q.x(), q.y(), q.z());
  out << "# .PCD v0.7 - written by afford_scene_source (frame_id " << cloud.frame_id << ")\n"
      << "VERSION 0.7\nFIELDS" << names.str() << "\nSIZE" << sizes.str() << "\nTYPE" << types.str()
      << "\nCOUNT" << counts.str() << "\nWIDTH " << cloud.width << "\nHEIGHT " << cloud.height
      << "\nVIEWPOINT " << viewpoint << "\nPOINTS " << cloud.point_count() << "\nDATA binary\n";
  // Rows may carry padding beyond width * point_step: PCD has none, so rows are written one by one.
  const std::size_t row_bytes = std::size_t(cloud.width) * cloud.point_step;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    out.write(reinterpret_cast<const char*>(cloud.data.data() + std::size_t(row) * cloud.row_step),
              static_cast<std::streamsize>(row_bytes));
  }
  if (!out) throw InvalidInput(path + ": write failed (disk full?)");
}

}  // namespace afford::scene_source
