// Errors (DESIGN.md style rule 4): bugs abort through AFFORD_DEMAND; bad input or configuration
// throws InvalidInput with the offending values in the message, caught once at the edge.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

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
// The same for a fixed message: no string is made unless it is thrown (checks in inner loops).
inline void require_input(bool condition, const char* message) {
  if (!condition) throw InvalidInput(message);
}

// Text from outside the program made safe to log or echo: at most `max_bytes` bytes of it, each
// control character, DEL, backslash and non-ASCII byte written as an escape (\n, \t, \\, \xNN),
// and "...(+N bytes)" when it was cut. A peer's 8 MB frame_id or a label carrying "\n" and ANSI
// escapes then costs one short line and forges none.
std::string printable(std::string_view text, std::size_t max_bytes = 120);

// True when `name` is 1..max_bytes bytes of ASCII letters, digits and the characters of `extra`
// (e.g. "_-" or "_/"): what afford accepts as a label, end effector, planner or field name.
bool is_name(std::string_view name, std::size_t max_bytes, std::string_view extra);

// True when `id` can be echoed as a request id: at most 256 bytes, no control characters.
bool is_request_id(std::string_view id);

namespace detail {
[[noreturn]] void demand_failed(const char* condition, const char* file, int line);
}  // namespace detail

}  // namespace afford

// A programming error: the condition must hold whatever the input. Aborts with a message.
#define AFFORD_DEMAND(condition)                                                       \
  do {                                                                                 \
    if (!(condition)) ::afford::detail::demand_failed(#condition, __FILE__, __LINE__); \
  } while (false)
