// afford_fuzz_seeds DIR: the fuzzers' seed corpus, DIR/<target>/<seed>, made by our own writers
// (so every seed is a valid input of its parser) plus the text variants they do not write.
// Generated at build time: the seeds are binary files, which the repository does not hold.
#include <pcl/io/pcd_io.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "afford/common/config.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/demonstration_learning/demonstrations.hpp"
#include "afford/reachability/stability_map.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace fs = std::filesystem;
namespace cloud = afford::cloud;

namespace {

void write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// A 4x3 organized cloud with xyz, rgb and a label, a NaN pixel among them.
cloud::CloudMessage small_cloud() {
  cloud::CloudMessage m;
  m.frame_id = "camera_optical";
  m.width = 4, m.height = 3;
  m.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"rgb", 12, 7, 1}, {"label", 16, 6, 1}};
  m.point_step = 20, m.row_step = 80;
  m.data.resize(240);
  for (std::uint32_t i = 0; i < 12; ++i) {
    float xyz[3] = {0.1f * float(i % 4), 0.1f * float(i / 4), 1.0f + 0.01f * float(i)};
    if (i == 5) xyz[2] = std::nanf("");
    std::memcpy(&m.data[i * 20], xyz, 12);
    const std::uint32_t rgb = 0x00ff8040u + i, label = i % 3;
    std::memcpy(&m.data[i * 20 + 12], &rgb, 4);
    std::memcpy(&m.data[i * 20 + 16], &label, 4);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::cout << "usage: afford_fuzz_seeds DIR   (writes DIR/<target>/<seed> for every fuzz target)\n";
    return argc == 2 ? 0 : 2;
  }
  const fs::path dir = argv[1];
  try {
    for (const char* target :
         {"pcd", "ply", "depth_image", "point_cloud2", "yaml", "stability_map", "demonstrations"}) {
      fs::create_directories(dir / target);
    }
    // PCD: our binary writer, PCL's binary_compressed writer (ours writes none), plus ascii.
    afford::scene_source::write_pcd_file(small_cloud(), {}, (dir / "pcd/binary.pcd").string());
    {
      const cloud::CloudMessage m = small_cloud();
      pcl::PCLPointCloud2 c;
      c.width = m.width, c.height = m.height, c.point_step = m.point_step, c.row_step = m.row_step,
      c.data = m.data;
      for (const auto& f : m.fields) {
        pcl::PCLPointField pf;
        pf.name = f.name, pf.offset = f.offset, pf.datatype = f.datatype, pf.count = f.count;
        c.fields.push_back(pf);
      }
      if (pcl::PCDWriter().writeBinaryCompressed((dir / "pcd/compressed.pcd").string(), c) != 0) {
        throw std::runtime_error("cannot write the binary_compressed PCD seed");
      }
    }
    write(dir / "pcd/ascii.pcd",
          "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
          "3\nHEIGHT 1\n"
          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0.1 0.2 1.0 4.2108e+06\n0 0 0 0\nnan nan nan 0\n");
    // PLY: ascii and binary little endian.
    write(dir / "ply/ascii.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
          "0 0 1 255 0 0\n0.1 0 1 0 255 0\n0 0.1 1 0 0 255\n");
    {
      std::string ply =
          "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
          "property float z\nend_header\n";
      const float v[6] = {0.f, 0.f, 1.f, 0.5f, 0.25f, 2.f};
      ply.append(reinterpret_cast<const char*>(v), sizeof v);
      write(dir / "ply/binary.ply", ply);
    }
    // Depth images: 16-bit PNG and PGM (millimetres; zero = invalid).
    cv::Mat depth(6, 8, CV_16UC1);
    for (int r = 0; r < depth.rows; ++r)
      for (int c = 0; c < depth.cols; ++c)
        depth.at<std::uint16_t>(r, c) = (r == 2 && c == 3) ? 0 : 800 + 10 * r + c;
    cv::imwrite((dir / "depth_image/depth.png").string(), depth);
    cv::imwrite((dir / "depth_image/depth.pgm").string(), depth);
    // PointCloud2 as a DDS reader receives it: CDR with its encapsulation header.
    {
      sensor_msgs::msg::PointCloud2 message;
      afford::dds::to_msg(small_cloud(), message);
      sensor_msgs::msg::PointCloud2PubSubType type;
      eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
      if (!type.serialize(&message, &payload))
        throw std::runtime_error("cannot serialize the PointCloud2 seed");
      write(dir / "point_cloud2/cloud.cdr",
            std::string(reinterpret_cast<const char*>(payload.data), payload.length));
    }
    // YAML: scene_source's parameters as --print-config prints them, and a depth-image variant.
    afford::scene_source::SceneSourceParams params;
    write(dir / "yaml/defaults.yaml", afford::config::to_yaml(params));
    params.inputs = {"a.png", "b.pcd"};
    params.depth.kind = "kinect_disparity";
    params.camera_position = {0, 0, 1.5};
    write(dir / "yaml/inputs.yaml", afford::config::to_yaml(params));
    // A small stability map with a few reached cells.
    {
      afford::reachability::MapHeader h;
      h.robot_name = "afford_humanoid", h.end_effector = "left_hand", h.tip_link = "l_hand",
      h.support = "both_feet";
      h.position_resolution = 0.2, h.orientation_resolution = 1.6;
      h.min = Eigen::Vector3d(-0.2, -0.2, 0.6);
      h.position_cells = {2, 2, 2};
      h.orientation_cells = {4, 2, 4};
      afford::reachability::StabilityMap map(h);
      std::vector<std::uint8_t> s(map.header().cell_count(), 0), m(s.size(), 0);
      for (std::size_t i = 0; i < s.size(); i += 3) s[i] = static_cast<std::uint8_t>(i), m[i] = 200;
      map.merge_max(s, m);
      map.set_counts(1000, 120);
      map.save((dir / "stability_map/small.map").string());
    }
    // Demonstrations: what format_demonstration writes, with a comment and a blank line.
    {
      afford::demonstration_learning::Demonstration d;
      d.object_id = "cup_01";
      d.blob << 40.0, 3.0, 3.0, 25.0;
      d.centroid = Eigen::Vector3d(0.1, -0.05, 0.9);
      d.hand_position = Eigen::Vector3d(0, 0, 0.08);
      write(dir / "demonstrations/demos.txt", "# object b00 b01 b10 b11 cx cy cz px py pz qx qy qz qw\n" +
                                                  afford::demonstration_learning::format_demonstration(d) +
                                                  "\n\n" +
                                                  "box 12 0 0 9 0 0 1 0.05 0 0 0 0 0.7071068 0.7071068\n");
    }
  } catch (const std::exception& e) {
    std::cerr << "afford_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  std::cout << "seeds written to " << dir.string() << "\n";
  return 0;
}
