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

// printf's format, as a string (up to 255 characters).
inline std::string formatted(const char* format, ...) __attribute__((format(printf, 1, 2)));
inline std::string formatted(const char* format, ...) {
  char b[256];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  return b;
}

} // namespace femxdem::apps
