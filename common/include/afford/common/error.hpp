// Errors (DESIGN.md style rule 4): bugs abort through AFFORD_DEMAND; bad input or configuration
// throws InvalidInput with the offending values in the message, caught once at the edge.
#pragma once

#include <stdexcept>
#include <string>

namespace afford {

// Bad input or configuration: a file, a field or a value from outside the program.
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InvalidInput(message) unless `condition` holds: for checking configuration and input.
inline void require_input(bool condition, const std::string& message) {
  if (!condition) throw InvalidInput(message);
}

namespace detail {
[[noreturn]] void demand_failed(const char* condition, const char* file, int line);
}  // namespace detail

}  // namespace afford

// A programming error: the condition must hold whatever the input. Aborts with a message.
#define AFFORD_DEMAND(condition)                                            \
  do {                                                                      \
    if (!(condition)) ::afford::detail::demand_failed(#condition, __FILE__, __LINE__); \
  } while (false)
