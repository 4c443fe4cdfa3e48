// afford_monitor: listens to afford's topics and prints what arrives — topic, DDS type name,
// points (decoded and validated like any consumer would), rate. With --count it is also the
// check that frames arrive: exit 0 once N clouds came, 3 on timeout.
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/cli.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/shutdown.hpp"
#include "afford/monitor/topic_stats.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace {

// Colour and depth of an organized cloud side by side, so a person can see what arrived.
void write_snapshot(const afford::cloud::Cloud& cloud, const std::string& path) {
  const int w = static_cast<int>(cloud.points.width), h = static_cast<int>(cloud.points.height);
  if (h <= 1) throw afford::InvalidInput("--snapshot: the last cloud is unorganized (" + std::to_string(w) + " points)");
  float z_min = INFINITY, z_max = -INFINITY;
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.z)) {
      z_min = std::min(z_min, p.z);
      z_max = std::max(z_max, p.z);
    }
  }
  cv::Mat image(h, 2 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat depth(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud.points[std::size_t(v) * w + u];
      if (!std::isfinite(p.z)) continue;
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
      const float t = z_max > z_min ? (p.z - z_min) / (z_max - z_min) : 0.0f;
      depth.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(255 - 230 * t);
    }
  }
  cv::Mat depth_colour;
  cv::applyColorMap(depth, depth_colour, cv::COLORMAP_INFERNO);
  depth_colour.setTo(cv::Scalar(0, 0, 0), depth == 0);
  depth_colour.copyTo(image(cv::Rect(w, 0, w, h)));
  if (!cv::imwrite(path, image)) throw afford::InvalidInput(path + ": cannot write PNG");
}

}  // namespace

int main(int argc, char** argv) {

  CLI::App app{
      "afford_monitor: subscribes to /afford/camera/points, /afford/camera/imu and /afford/status and prints "
      "what arrives (topic, DDS type, points, rate). Clouds are decoded and validated as a consumer would."};
  afford::dds::CommonOptions common;
  common.node.status_period = 0.0;  // a listener, not a component: no heartbeat of its own
  afford::dds::add_common_options(app, common);
  double duration = 0.0, timeout = 0.0;
  std::uint64_t expect = 0;
  std::string json_file;
  bool quiet = false;
  std::string snapshot_file;
  app.add_option("--duration", duration, "stop after this many seconds (0: until Ctrl-C)");
  app.add_option("--count", expect, "stop with exit 0 once this many valid clouds arrived");
  app.add_option("--timeout", timeout, "with --count: give up after this many seconds (exit 3)");
  app.add_option("--json", json_file, "write a summary (counts, rates, last cloud) as JSON here");
  app.add_flag("-q,--quiet", quiet, "print only the summary");
  app.add_option("--snapshot", snapshot_file,
                 "write the last organized cloud as a PNG here: colours left, depth right (near = bright)");

  return afford::dds::run_main(app, common, "monitor", argc, argv, [&]() -> int {
    auto log = afford::log::get("monitor");
    afford::dds::Participant participant(common.node.participant);
    std::mutex mutex;
    afford::monitor::TopicStats cloud_stats, imu_stats, status_stats;
    std::uint64_t valid_clouds = 0, invalid_clouds = 0;
    nlohmann::json last_cloud = nlohmann::json::object();
    afford::cloud::CloudMessage cloud_message;
    afford::cloud::Cloud decoded;
    const std::string points_type = sensor_msgs::msg::PointCloud2PubSubType().getName();

    auto on_error = [&](const std::string& topic, const std::string& what) {
      log->error("{}: {}", topic, what);
    };
    afford::dds::Reader<sensor_msgs::msg::PointCloud2PubSubType> points(
        participant, "/afford/camera/points", "sensor_stream",
        [&](sensor_msgs::msg::PointCloud2& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          const std::size_t bytes = m.data().size();
          cloud_stats.add(bytes);
          afford::dds::to_cloud_message(m, cloud_message);
          try {
            afford::cloud::decode(cloud_message, decoded);
          } catch (const std::exception& e) {
            ++invalid_clouds;
            log->warn("rt/afford/camera/points: invalid cloud: {}", e.what());
            return;
          }
          ++valid_clouds;
          std::string fields;
          for (const auto& f : cloud_message.fields) fields += (fields.empty() ? "" : ",") + f.name;
          last_cloud = {{"width", cloud_message.width},
                        {"height", cloud_message.height},
                        {"finite_points", decoded.finite_count()},
                        {"fields", fields},
                        {"frame_id", cloud_message.frame_id},
                        {"bytes", bytes}};
          if (!quiet) {
            std::cout << "rt/afford/camera/points  " << points_type << "  " << cloud_message.width << "x"
                      << cloud_message.height << "  " << decoded.finite_count() << " finite points  fields "
                      << fields << "  frame '" << cloud_message.frame_id << "'  " << bytes / 1024 << " KiB  "
                      << std::fixed << std::setprecision(1) << cloud_stats.rate() << " Hz" << std::endl;
          }
        },
        on_error);
    afford::dds::Reader<sensor_msgs::msg::ImuPubSubType> imu(
        participant, "/afford/camera/imu", "sensor_stream",
        [&](sensor_msgs::msg::Imu& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          imu_stats.add(sizeof(m));
          if (!quiet && imu_stats.count() % 10 == 1) {
            const auto& a = m.linear_acceleration();
            std::cout << "rt/afford/camera/imu     " << sensor_msgs::msg::ImuPubSubType().getName()
                      << "  linear_acceleration (" << std::setprecision(2) << a.x() << ", " << a.y() << ", "
                      << a.z() << ") m/s^2  " << std::setprecision(1) << imu_stats.rate() << " Hz" << std::endl;
          }
        },
        on_error);
    afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType> status(
        participant, "/afford/status", "status",
        [&](afford_msgs::msg::ComponentStatus& m, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          status_stats.add(sizeof(m));
          if (!quiet) {
            std::string counters;
            for (const auto& c : m.counters()) counters += " " + c.name() + "=" + std::to_string(c.value());
            std::cout << "rt/afford/status         " << afford_msgs::msg::ComponentStatusPubSubType().getName()
                      << "  " << m.component_name() << " pid " << m.pid() << " state " << int(m.state())
                      << counters << (m.last_error().empty() ? "" : "  last_error: " + m.last_error())
                      << std::endl;
          }
        },
        on_error);

    const auto start = std::chrono::steady_clock::now();
    int exit_code = 0;
    while (!afford::dds::shutdown_requested()) {
      afford::dds::wait_for_shutdown(std::chrono::milliseconds(100));
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (expect > 0 && valid_clouds >= expect) break;
      }
      if (expect > 0 && timeout > 0.0 && elapsed >= timeout) {
        log->error("timeout: {} of {} clouds after {:.1f} s", valid_clouds, expect, elapsed);
        exit_code = 3;
        break;
      }
      if (duration > 0.0 && elapsed >= duration) break;
    }
    std::lock_guard<std::mutex> lock(mutex);
    nlohmann::json summary = {{"points", {{"topic", "rt/afford/camera/points"},
                                          {"type", points_type},
                                          {"received", cloud_stats.count()},
                                          {"valid", valid_clouds},
                                          {"invalid", invalid_clouds},
                                          {"rate_hz", cloud_stats.rate()},
                                          {"last", last_cloud}}},
                              {"imu", {{"received", imu_stats.count()}}},
                              {"status", {{"received", status_stats.count()}}}};
    if (!snapshot_file.empty() && valid_clouds > 0) {
      write_snapshot(decoded, snapshot_file);
      std::cout << "snapshot of the last cloud written to " << snapshot_file << std::endl;
    }
    std::cout << "summary: " << cloud_stats.count() << " clouds (" << valid_clouds << " valid, " << invalid_clouds
              << " invalid), " << imu_stats.count() << " imu, " << status_stats.count() << " status messages"
              << std::endl;
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      if (!out) throw afford::InvalidInput(json_file + ": cannot open for writing");
      out << summary.dump(2) << "\n";
    }
    return exit_code;
  });
}
