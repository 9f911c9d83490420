#pragma once
// printf-style formatting of the numbers in goal reasons and log lines (private to the library).
#include <cstdio>
#include <string>

namespace pivot::operator_gateway::internal {

// Up to three doubles into `format`; reasons are short (256 characters at most).
inline std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace pivot::operator_gateway::internal
