// Pixel-grid helpers shared by the perception stages. Internal to afford_perception_core.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <deque>
#include <vector>

#include "afford/perception/depth_model.hpp"

namespace afford::perception::detail {

// Theta (whole-body paper eq. 3) from a layer image: both measured, layers at most 2 apart.
inline bool theta(const std::vector<std::int32_t>& layers, std::uint32_t a, std::uint32_t b) {
  return layers[a] != kNoLayer && layers[b] != kNoLayer && std::abs(layers[a] - layers[b]) <= 2;
}

// A first-in first-out queue of pixels for floods in which every pixel enters at most once: a
// vector and its head, kept with its capacity from frame to frame (a std::deque allocates as it
// grows and frees its blocks as it drains).
struct PixelFifo {
  std::vector<std::uint32_t> items;
  std::size_t head = 0;
  void clear() {
    items.clear();
    head = 0;
  }
  bool empty() const { return head == items.size(); }
  std::uint32_t front() const { return items[head]; }
  void pop_front() { ++head; }
  void push_back(std::uint32_t i) { items.push_back(i); }
};

// Lists of pixel (or sample) indices reused from frame to frame: the first size() are in use; a
// list keeps its capacity when the pool is cleared, so a frame like the last allocates nothing.
class PixelLists {
 public:
  void clear() { used_ = 0; }
  std::size_t size() const { return used_; }
  // A new, empty list at the end.
  std::vector<std::uint32_t>& add() {
    if (used_ == lists_.size()) lists_.emplace_back();
    std::vector<std::uint32_t>& list = lists_[used_++];
    list.clear();
    return list;
  }
  // Exactly `count` empty lists.
  void reset(std::size_t count) {
    clear();
    for (std::size_t k = 0; k < count; ++k) add();
  }
  std::vector<std::uint32_t>& operator[](std::size_t k) { return lists_[k]; }
  const std::vector<std::uint32_t>& operator[](std::size_t k) const { return lists_[k]; }
  std::vector<std::uint32_t>& back() { return lists_[used_ - 1]; }

 private:
  std::vector<std::vector<std::uint32_t>> lists_;
  std::size_t used_ = 0;
};

// Breadth-first flood over the 4-neighbours of a w x h row-major pixel grid (`queue`: a
// PixelFifo or a std::deque): for every pixel i
// taken from `queue` and every neighbour j with accept(i, j), take(i, j) is called and j queued.
// accept must reject what was taken already.
template <class Queue, class Accept, class Take>
void flood4(Queue& queue, int w, int h, Accept&& accept, Take&& take) {
  while (!queue.empty()) {
    const std::uint32_t i = queue.front();
    queue.pop_front();
    const int u = int(i % std::uint32_t(w)), v = int(i / std::uint32_t(w));
    const std::uint32_t uw = std::uint32_t(w);
    const bool inside[4] = {u + 1 < w, u > 0, v + 1 < h, v > 0};
    const std::uint32_t next[4] = {i + 1, i - 1, i + uw, i - uw};
    for (int k = 0; k < 4; ++k) {
      if (!inside[k] || !accept(i, next[k])) continue;
      take(i, next[k]);
      queue.push_back(next[k]);
    }
  }
}

}  // namespace afford::perception::detail
