// Buffers reused from frame to frame keep the capacity of the largest input they ever held: one
// outsized sample (a 100 MB cloud from a misconfigured or hostile peer) would hold its memory for
// good. OutsizedInputs tells a worker when to let such buffers go, from the sizes of the inputs
// it has recently processed.
#pragma once

#include <cstddef>
#include <deque>

namespace afford {

class OutsizedInputs {
 public:
  // The last `window` input sizes are remembered; buffers are released when what they hold (the
  // largest input since the last release) is more than `factor` times the median recent input,
  // and more than `floor_bytes` (small buffers are not worth reallocating).
  explicit OutsizedInputs(std::size_t window = 16, double factor = 2.0,
                          std::size_t floor_bytes = std::size_t(8) << 20);

  // After processing an input of `bytes`: when the buffers sized by the inputs so far should be
  // released now (the caller releases them; the next input allocates what it needs), the size of
  // the input they were grown for; else 0.
  std::size_t release_after(std::size_t bytes);

  // The largest input since the last release: what the buffers are sized for.
  std::size_t retained() const { return retained_; }

 private:
  std::size_t window_;
  double factor_;
  std::size_t floor_;
  std::deque<std::size_t> recent_;
  std::size_t retained_ = 0;
};

// Gives the heap's free memory back to the system (glibc's malloc_trim), so that released buffers
// leave the resident set too; a no-op elsewhere.
void return_free_memory();

// Releases a container's storage (clear() keeps it).
template <class Container>
void release(Container& c) {
  Container().swap(c);
}

}  // namespace afford
