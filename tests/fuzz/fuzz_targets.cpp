// libFuzzer targets for every parser of outside data. One source, one binary
// per target: AFFORD_FUZZ_TARGET selects which parser the input goes to.
//   pcd, ply            read_cloud_file (PCD ascii/binary/binary_compressed; PLY ascii/binary)
//   depth_image         read_depth_image (16-bit PNG, TIFF, PGM through OpenCV)
//   point_cloud2        a CDR-serialized sensor_msgs/PointCloud2, as a DDS reader receives it,
//                       then to_cloud_message, validate and decode
//   yaml                a component's YAML parameters (scene_source's, the largest)
//   stability_map       StabilityMap::load
//   demonstrations      read_demonstrations
// The contract under test: a parser returns a valid result or throws InvalidInput naming what is
// wrong. Anything else — a crash, a sanitizer report, another exception escaping, an allocation
// beyond libFuzzer's limit, a result that does not validate — is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "afford/common/cloud_message.hpp"
#include "afford/common/config.hpp"
#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/participant.hpp"
#include "afford/demonstration_learning/demonstrations.hpp"
#include "afford/reachability/stability_map.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

#ifndef AFFORD_FUZZ_TARGET
#error "AFFORD_FUZZ_TARGET must name the target (see tests/fuzz/CMakeLists.txt)"
#endif

namespace {

constexpr bool is(const char* target) {
  const char* a = AFFORD_FUZZ_TARGET;
  while (*a != '\0' && *a == *target) ++a, ++target;
  return *a == *target;
}

// The parsers read files: the input goes to one per process, with the extension they dispatch on.
std::string as_file(const std::uint8_t* data, std::size_t size, const char* extension) {
  static const std::string path = "/tmp/afford_fuzz_" + std::to_string(::getpid()) + extension;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

// A parsed cloud must be one the rest of the pipeline accepts.
void check_cloud(const afford::cloud::CloudMessage& message) {
  afford::cloud::validate(message);
  const auto cloud = afford::cloud::decode(message);
  if (cloud.points.size() != message.point_count()) __builtin_trap();
}

void run(const std::uint8_t* data, std::size_t size) {
  if (is("pcd")) {
    check_cloud(afford::scene_source::read_cloud_file(as_file(data, size, ".pcd")));
  } else if (is("ply")) {
    check_cloud(afford::scene_source::read_cloud_file(as_file(data, size, ".ply")));
  } else if (is("depth_image")) {
    // OpenCV picks the decoder from the content; the extension only passes the reader's check.
    check_cloud(afford::scene_source::read_depth_image(as_file(data, size, ".png"), {}, {}));
  } else if (is("point_cloud2")) {
    afford::dds::CheckedType<sensor_msgs::msg::PointCloud2PubSubType> type;  // what every afford Reader uses
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
    if (size > 0) std::memcpy(payload.data, data, size);
    payload.length = static_cast<std::uint32_t>(size);
    sensor_msgs::msg::PointCloud2 message;
    if (!type.deserialize(&payload, &message)) return;  // Fast DDS drops what does not deserialize
    afford::cloud::CloudMessage cloud;
    afford::dds::to_cloud_message(message, cloud);
    check_cloud(cloud);
  } else if (is("yaml")) {
    afford::scene_source::SceneSourceParams params;
    afford::config::load_yaml_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml",
                                     params);
  } else if (is("stability_map")) {
    const auto map = afford::reachability::StabilityMap::load(as_file(data, size, ".map"));
    if (map.stability_cells().size() != map.header().cell_count()) __builtin_trap();
  } else if (is("demonstrations")) {
    std::vector<afford::demonstration_learning::LineError> errors;
    for (auto& d : afford::demonstration_learning::read_demonstrations(as_file(data, size, ".txt"), errors)) {
      afford::demonstration_learning::validate(d, "fuzzed demonstration");
    }
  } else {
    static_assert(sizeof(AFFORD_FUZZ_TARGET) > 1, "unknown AFFORD_FUZZ_TARGET");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    run(data, size);
  } catch (const afford::InvalidInput&) {
    // The documented refusal.
  }
  return 0;
}
