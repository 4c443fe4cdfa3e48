#include "afford/common/memory.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace afford {

OutsizedInputs::OutsizedInputs(std::size_t window, double factor, std::size_t floor_bytes)
    : window_(std::max<std::size_t>(window, 1)), factor_(std::max(factor, 1.0)), floor_(floor_bytes) {}

std::size_t OutsizedInputs::release_after(std::size_t bytes) {
  recent_.push_back(bytes);
  if (recent_.size() > window_) recent_.pop_front();
  retained_ = std::max(retained_, bytes);
  // The lower median: with two inputs, one outsized and one typical, the typical one.
  std::vector<std::size_t> sorted(recent_.begin(), recent_.end());
  const auto mid = sorted.begin() + std::ptrdiff_t((sorted.size() - 1) / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  const double typical = double(std::max(*mid, floor_));
  if (double(retained_) <= factor_ * typical) return 0;
  return std::exchange(retained_, 0);
}

void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace afford
