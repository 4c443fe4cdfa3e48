#include "afford/common/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace afford::detail {

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "afford: internal error: AFFORD_DEMAND(%s) failed at %s:%d\n", condition,
               file, line);
  std::abort();
}

}  // namespace afford::detail
