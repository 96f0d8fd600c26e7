// Number formatting for human-readable reasons (not for the JSON output,
// which prints full precision).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace vacgrasp::grasp {

// Up to 4 significant digits, no trailing zeros: 0.0144, 2.668, 12.3, 1.2e-05.
inline std::string fmt(double v) {
  if (v == 0.0 || std::abs(v) < 1e-15) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace vacgrasp::grasp
