// The third-party headers most of afford's translation units parse, precompiled once (AFFORD_PCH,
// GCC; cmake/afford_pch.cmake) for every target that does not link Fast DDS; afford_pch_dds.hpp
// adds Fast DDS's for those that do. Only headers whose parse time counts and that never change
// between builds: the standard library, Eigen, spdlog, PCL's point cloud, yaml-cpp. Code still
// includes what it uses: the sanitizer build (clang, no precompiled header) fails on a file that
// relies on these.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
