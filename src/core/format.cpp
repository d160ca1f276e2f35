#include "salsa/core/format.hpp"

#include <cstdio>

namespace salsa {

std::string format_bytes(double bytes) {
  char buf[32];
  const auto big = [&](double v, const char* unit) {
    std::snprintf(buf, sizeof buf, v < 10.0 ? "%.1f %s" : v < 1000.0 ? "%.0f %s" : "%.3g %s", v, unit);
  };
  if (bytes >= 1e12) big(bytes / 1e12, "TB");
  else if (bytes >= 1e9) big(bytes / 1e9, "GB");
  else std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
  return buf;
}

}  // namespace salsa
