#pragma once
// Numbers in messages, reports and scripts: printf's %g with a chosen number
// of significant digits (6 is what std::ostream prints by default). The one
// way a message prints a double: std::to_string(double) and %f print 1e300
// as 301 digits and 1e-300 as 0.000000.
#include <cmath>
#include <cstdio>
#include <string>

namespace roadprof {

inline std::string FormatNumber(double v, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

// A table cell (CSV, markdown): the number, or empty when it is not finite
// (a score that does not exist for that row).
inline std::string FormatCell(double v, int significant = 6) {
  return std::isfinite(v) ? FormatNumber(v, significant) : std::string();
}

}  // namespace roadprof
