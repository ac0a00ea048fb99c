#pragma once
// Printing from a command that every MPI rank runs: rank 0 alone prints (the progress
// lines, the summary), every rank runs the same solve.
#include <cstdarg>
#include <cstdio>
#include <string>

namespace femxdem::apps {

inline bool gRoot = true; // this rank prints (the command sets it: rank 0)

inline void say(const char* format, ...) __attribute__((format(printf, 1, 2)));
inline void say(const char* format, ...) {
  if (!gRoot) return;
  va_list ap;
  va_start(ap, format);
  std::vprintf(format, ap);
  va_end(ap);
}

// One number in printf's format, as a string.
inline std::string formatted(const char* format, double x) {
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

} // namespace femxdem::apps
