#include "afford/common/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace afford {

std::string printable(std::string_view text, std::size_t max_bytes) {
  std::string out;
  const std::size_t n = text.size() < max_bytes ? text.size() : max_bytes;
  out.reserve(n + 16);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c < 0x20 || c >= 0x7f) {
      char hex[5];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (n < text.size()) out += "...(+" + std::to_string(text.size() - n) + " bytes)";
  return out;
}

bool is_name(std::string_view name, std::size_t max_bytes, std::string_view extra) {
  if (name.empty() || name.size() > max_bytes) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    extra.find(c) != std::string_view::npos;
    if (!ok) return false;
  }
  return true;
}

bool is_request_id(std::string_view id) {
  if (id.size() > 256) return false;
  for (char c : id) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  }
  return true;
}

}  // namespace afford

namespace afford::detail {

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "afford: internal error: AFFORD_DEMAND(%s) failed at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace afford::detail
