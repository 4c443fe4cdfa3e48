// Two processes exchanging PointCloud2 over DDS on loopback: afford_scene_source publishes,
// this test (and afford_monitor) subscribe. Each test has its own domain id.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "afford/common/point_cloud.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/participant.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "process.hpp"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "test_support.hpp"

using namespace std::chrono_literals;
using afford::test::ChildProcess;
using afford::test::eventually;

namespace {

const std::string kBin = AFFORD_BIN_DIR;
const std::string kQos = AFFORD_SOURCE_DIR "/qos/afford_qos.xml";

afford::dds::ParticipantOptions options(int domain) {
  afford::dds::ParticipantOptions o;
  o.transport = "loopback";
  o.domain_id = domain;
  o.qos_file = kQos;
  return o;
}

// Collects clouds and status messages published by another process.
struct Listener {
  afford::dds::Participant participant;
  std::mutex mutex;
  std::vector<afford::cloud::Cloud> clouds;
  std::vector<afford_msgs::msg::ComponentStatus> statuses;
  std::atomic<int> imu{0};
  afford::dds::Reader<sensor_msgs::msg::PointCloud2PubSubType> points;
  afford::dds::Reader<sensor_msgs::msg::ImuPubSubType> imu_reader;
  afford::dds::Reader<afford_msgs::msg::ComponentStatusPubSubType> status;

  explicit Listener(int domain)
      : participant(options(domain)),
        points(participant, "/afford/camera/points", "sensor_stream",
               [this](sensor_msgs::msg::PointCloud2& m, const auto&) {
                 afford::cloud::CloudMessage message;
                 afford::dds::to_cloud_message(m, message);
                 auto cloud = afford::cloud::decode(message);
                 std::lock_guard<std::mutex> lock(mutex);
                 clouds.push_back(std::move(cloud));
               }),
        imu_reader(participant, "/afford/camera/imu", "sensor_stream",
                   [this](sensor_msgs::msg::Imu&, const auto&) { ++imu; }),
        status(participant, "/afford/status", "status",
               [this](afford_msgs::msg::ComponentStatus& s, const auto&) {
                 std::lock_guard<std::mutex> lock(mutex);
                 statuses.push_back(s);
               }) {}
  std::size_t cloud_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return clouds.size();
  }
};

}  // namespace

TEST(TwoProcesses, SyntheticCloudsArriveAndTheSourceStopsOnSigterm) {
  constexpr int kDomain = 121;
  Listener listener(kDomain);
  ChildProcess source({kBin + "/afford_scene_source", "--transport", "loopback", "--domain",
                       std::to_string(kDomain), "--qos-file", kQos, "--rate", "10", "--status-period", "0.2",
                       "--log-level", "warn"});
  ASSERT_TRUE(eventually([&] { return listener.cloud_count() >= 3; }, 120s))
      << "no clouds from afford_scene_source";
  {
    std::lock_guard<std::mutex> lock(listener.mutex);
    const auto& c = listener.clouds.back();
    EXPECT_EQ(c.points.width, 640u);
    EXPECT_EQ(c.points.height, 480u);
    EXPECT_EQ(c.frame_id, "camera_optical");
    EXPECT_TRUE(c.has_color);
    ASSERT_NE(c.find_extra("label"), nullptr);
    // The table scene fills most of the image; the sensor model loses a few percent.
    EXPECT_GT(c.finite_count(), 200000u);
  }
  EXPECT_TRUE(eventually([&] { return listener.imu > 0; }, 60s));
  source.signal(SIGTERM);
  const auto code = source.wait(10s);
  ASSERT_TRUE(code.has_value()) << "afford_scene_source did not stop on SIGTERM";
  EXPECT_EQ(*code, 0);
  std::lock_guard<std::mutex> lock(listener.mutex);
  bool saw_running = false;
  for (const auto& s : listener.statuses) {
    if (s.component_name() != "scene_source") continue;
    saw_running |= s.state() == 1;
  }
  EXPECT_TRUE(saw_running);
}

TEST(TwoProcesses, MonitorReceivesWhatTheSourcePublishes) {
  constexpr int kDomain = 122;
  const std::string summary =
      std::filesystem::temp_directory_path() / ("afford_monitor_" + std::to_string(::getpid()) + ".json");
  ChildProcess source({kBin + "/afford_scene_source", "--transport", "loopback", "--domain",
                       std::to_string(kDomain), "--qos-file", kQos, "--scene", "valve", "--rate", "10",
                       "--log-level", "warn"});
  ChildProcess monitor({kBin + "/afford_monitor", "--transport", "loopback", "--domain",
                        std::to_string(kDomain), "--qos-file", kQos, "--count", "3", "--timeout", "120",
                        "--quiet", "--json", summary});
  const auto code = monitor.wait(150s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << "afford_monitor did not get 3 valid clouds";
  std::ifstream in(summary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("sensor_msgs::msg::dds_::PointCloud2_"), std::string::npos) << text;
  std::filesystem::remove(summary);
  source.signal(SIGINT);
  ASSERT_TRUE(source.wait(10s).has_value());
}

TEST(TwoProcesses, SourceReportsABadFileAndKeepsPublishingTheGoodOnes) {
  constexpr int kDomain = 123;
  const auto dir = std::filesystem::temp_directory_path() / ("afford_two_proc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZ> good(8, 6);
  for (auto& p : good) p = pcl::PointXYZ(0.0f, 0.0f, 1.0f);
  pcl::io::savePCDFileBinary((dir / "a_good.pcd").string(), good);
  std::ofstream(dir / "b_bad.pcd") << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\ngarbage\n";
  Listener listener(kDomain);
  ChildProcess source({kBin + "/afford_scene_source", "--transport", "loopback", "--domain",
                       std::to_string(kDomain), "--qos-file", kQos, "-i", dir.string(), "--rate", "20",
                       "--status-period", "0.2", "--log-level", "off"});
  ASSERT_TRUE(eventually([&] { return listener.cloud_count() >= 4; }, 120s));
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard<std::mutex> lock(listener.mutex);
        for (const auto& s : listener.statuses) {
          if (s.last_error().find("b_bad.pcd") != std::string::npos) return true;
        }
        return false;
      },
      60s))
      << "the bad file was not reported in ComponentStatus within 60 s";
  {
    std::lock_guard<std::mutex> lock(listener.mutex);
    for (const auto& c : listener.clouds) EXPECT_EQ(c.points.size(), 48u);
  }
  source.signal(SIGTERM);
  EXPECT_EQ(source.wait(10s).value_or(-100), 0);
  std::filesystem::remove_all(dir);
}

namespace {
std::string run_and_capture(std::vector<std::string> argv, int& exit_code) {
  const std::string out =
      std::filesystem::temp_directory_path() /
      ("afford_cli_" + std::to_string(::getpid()) + "_" + std::to_string(std::rand()) + ".txt");
  ChildProcess child(std::move(argv), out);
  exit_code = child.wait(30s).value_or(-100);
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(out);
  return text;
}
}  // namespace

TEST(Executables, DrawWritesAPngOfTheLabelsAskedForAndRefusesAnAmbiguousView) {
  int code = -1;
  const std::string png =
      (std::filesystem::temp_directory_path() / ("afford_draw_" + std::to_string(::getpid()) + ".png"))
          .string();
  const std::string log =
      run_and_capture({kBin + "/afford_draw", "--scene", "valve", "--labels", "Bi-Tn", "--png", png}, code);
  EXPECT_EQ(code, 0) << log;
  EXPECT_GT(std::filesystem::exists(png) ? std::filesystem::file_size(png) : 0u, 1000u) << log;
  EXPECT_NE(log.find("Bi-Tn: "), std::string::npos) << log;
  EXPECT_EQ(log.find("G-Pr: "), std::string::npos) << "a label not asked for was drawn: " << log;
  std::filesystem::remove(png);
  const std::string refused =
      run_and_capture({kBin + "/afford_draw", "--scene", "valve", "--cloud", "x.pcd", "--png", png}, code);
  EXPECT_EQ(code, 2) << refused;
  EXPECT_NE(refused.find("exactly one of --scene or --cloud"), std::string::npos) << refused;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(Executables, HelpPrintConfigAndBadYaml) {
  int code = -1;
  for (const char* exe : {"/afford_scene_source", "/afford_monitor", "/afford_perception"}) {
    const std::string help = run_and_capture({kBin + exe, "--help"}, code);
    EXPECT_EQ(code, 0) << exe;
    EXPECT_NE(help.find("--transport"), std::string::npos) << exe;
  }
  // --print-config output is valid input for -c, and reads back unchanged.
  const std::string printed =
      run_and_capture({kBin + "/afford_scene_source", "--scene", "ladder", "--print-config"}, code);
  ASSERT_EQ(code, 0) << printed;
  EXPECT_NE(printed.find("scene: \"ladder\""), std::string::npos) << printed;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string config = dir / ("afford_params_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(config) << printed;
  const std::string reprinted =
      run_and_capture({kBin + "/afford_scene_source", "-c", config, "--print-config"}, code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(reprinted, printed);
  // The command line overrides the file.
  const std::string overridden = run_and_capture(
      {kBin + "/afford_scene_source", "-c", config, "--scene", "valve", "--print-config"}, code);
  EXPECT_NE(overridden.find("scene: \"valve\""), std::string::npos);
  // Bad YAML: exit code 2 and a message naming file, line and key.
  std::ofstream(config) << "rate_hz: 10\nsensor:\n  baseline: wide\n";
  const std::string error = run_and_capture({kBin + "/afford_scene_source", "-c", config}, code);
  EXPECT_EQ(code, 2);
  EXPECT_NE(error.find(config + ":3:13: key 'sensor.baseline': expected a number, got 'wide'"),
            std::string::npos)
      << error;
  std::filesystem::remove(config);
  // An unknown scene is named, with the known ones.
  const std::string scene_error =
      run_and_capture({kBin + "/afford_scene_source", "--scene", "kitchen", "--domain", "124"}, code);
  EXPECT_EQ(code, 2);
  EXPECT_NE(scene_error.find(
                "unknown synthetic scene 'kitchen' (known: table, staircase, ladder, valve, wall, clutter)"),
            std::string::npos)
      << scene_error;
}

TEST(TwoProcesses, MonitorCountsAMalformedCloudAndKeepsServing) {
  constexpr int kDomain = 125;
  const std::string summary =
      std::filesystem::temp_directory_path() / ("afford_monitor_bad_" + std::to_string(::getpid()) + ".json");
  ChildProcess monitor({kBin + "/afford_monitor", "--transport", "loopback", "--domain",
                        std::to_string(kDomain), "--qos-file", kQos, "--count", "2", "--timeout", "120",
                        "--quiet", "--json", summary, "--log-level", "off"});
  afford::dds::Participant participant(options(kDomain));
  afford::dds::Writer<sensor_msgs::msg::PointCloud2PubSubType> writer(participant, "/afford/camera/points",
                                                                      "sensor_stream");
  ASSERT_TRUE(eventually([&] { return writer.matched_readers() > 0; }, 120s));
  std::this_thread::sleep_for(300ms);  // let the monitor's reader see our writer too
  afford::cloud::Cloud good;
  good.frame_id = "camera_optical";
  good.points.resize(4);
  for (auto& p : good.points) p.z = 1.0f;
  sensor_msgs::msg::PointCloud2 m;
  afford::dds::to_msg(afford::cloud::encode(good), m);
  sensor_msgs::msg::PointCloud2 bad = m;
  bad.row_step(bad.row_step() + 4);  // row_step * height no longer matches the data
  // Best effort: rounds of bad, good, good, until the monitor has its two good clouds and exits
  // (its own deadline is 120 s).
  const auto deadline = std::chrono::steady_clock::now() + 130s;
  while (std::chrono::steady_clock::now() < deadline && !monitor.wait(0ms).has_value()) {
    writer.write(bad);
    std::this_thread::sleep_for(50ms);
    writer.write(m);
    std::this_thread::sleep_for(50ms);
    writer.write(m);
    std::this_thread::sleep_for(100ms);
  }
  const auto code = monitor.wait(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
  std::ifstream in(summary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"invalid\": "), std::string::npos) << text;
  EXPECT_EQ(text.find("\"invalid\": 0"), std::string::npos)
      << "the malformed cloud was not counted: " << text;
  std::filesystem::remove(summary);
}

// The main job's pipeline as separate processes: scene_source -> afford_perception -> monitor.
// The monitor's summary holds the table top: a plane in the world frame whose normal is up.
TEST(Pipeline, SceneSourcePerceptionMonitor) {
  constexpr int kDomain = 126;  // its own: ctest runs the malformed-cloud test (125) beside it
  const std::string summary =
      std::filesystem::temp_directory_path() / ("afford_pipeline_" + std::to_string(::getpid()) + ".json");
  const std::vector<std::string> common = {"--transport", "loopback", "--domain",    std::to_string(kDomain),
                                           "--qos-file",  kQos,       "--log-level", "warn"};
  auto with = [&](std::vector<std::string> argv) {
    argv.insert(argv.end(), common.begin(), common.end());
    return argv;
  };
  ChildProcess perception(with({kBin + "/afford_perception"}));
  ChildProcess source(with({kBin + "/afford_scene_source", "--rate", "5"}));
  // Until 3 primitive arrays (the last one's patches with them) arrived, at most 120 s.
  ChildProcess monitor(with({kBin + "/afford_monitor", "--until", "primitives=3", "--until", "patches=3",
                             "--timeout", "120", "--quiet", "--json", summary}));
  const auto code = monitor.wait(150s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << "the monitor did not receive 3 primitive and 3 patch arrays within 120 s";
  std::ifstream in(summary);
  const auto json = nlohmann::json::parse(in);
  ASSERT_GT(json["primitives"]["received"].get<int>(), 0) << json.dump(2);
  EXPECT_EQ(json["primitives"]["frame_id"], "world");
  bool table_top = false;
  for (const auto& p : json["primitives"]["last"]) {
    const double z = p["position"][2].get<double>();
    if (p["type"] == "plane" && std::abs(z - 0.75) < 0.02 && p["up_deg"].get<double>() < 2.0)
      table_top = true;
  }
  EXPECT_TRUE(table_top) << json["primitives"].dump(2);
  EXPECT_GT(json["patches"]["last_count"].get<int>(), 20);
  std::filesystem::remove(summary);
  source.signal(SIGINT);
  perception.signal(SIGINT);
  EXPECT_TRUE(source.wait(10s).has_value());
  const auto perception_code = perception.wait(10s);
  ASSERT_TRUE(perception_code.has_value());
  EXPECT_EQ(*perception_code, 0);
}
