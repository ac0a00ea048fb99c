#pragma once
// Reading what the user wrote: numbers in text files, read whole or refused, with the
// file and line in the message.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::apps {

// The field without the blanks around it.
inline std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// True and the value when the whole field is one finite number ("0.5445abc" is not).
inline bool parseFiniteNumber(const std::string& field, double& value) {
  const std::string t = trimmed(field);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && errno != ERANGE && std::isfinite(value);
}

// The fields of one line of a CSV, split at the separator.
inline std::vector<std::string> splitFields(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  while (true) {
    const auto k = line.find(separator, start);
    out.push_back(line.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 1;
  }
  return out;
}

// "file:line: 'field' is not a finite number" for a field of a numeric row.
inline double numberAt(const std::string& field, const std::string& file, int line,
                       const std::string& column) {
  double v = 0;
  if (!parseFiniteNumber(field, v))
    throw std::runtime_error(file + ":" + std::to_string(line) + ": " + column + " '" +
                             trimmed(field) + "' is not a finite number");
  return v;
}

// An option's value must be a finite number in [lo, hi] ((lo, ... with openLo, ..., hi)
// with openHi): CLI11 then refuses "--max-cuts -1" before any work, naming the option.
inline CLI::Validator finiteIn(double lo, double hi, bool openLo = false, bool openHi = false) {
  std::ostringstream d;
  d << (openLo ? "(" : "[") << lo << ", " << hi << (openHi ? ")" : "]");
  const std::string range = d.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!parseFiniteNumber(text, v)) return "must be a finite number, not '" + text + "'";
        if (v < lo || v > hi || (openLo && v == lo) || (openHi && v == hi))
          return "must be in " + range + ", not " + text;
        return "";
      },
      "in " + range);
}
// A finite number in (-limit, 0) or (0, limit): an axial strain, whose sign says
// compression (+) or extension (-) and which cannot be zero.
inline CLI::Validator signedStrain(double limit) {
  std::ostringstream d;
  d << "(-" << limit << ", 0) or (0, " << limit << ")";
  const std::string range = d.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!parseFiniteNumber(text, v)) return "must be a finite number, not '" + text + "'";
        if (!(std::abs(v) > 0 && std::abs(v) < limit))
          return "must be in " + range + " (positive: compression, negative: extension), not " +
                 text;
        return "";
      },
      "in " + range);
}
constexpr double kInf = std::numeric_limits<double>::infinity();
inline CLI::Validator positive() {
  return finiteIn(0, kInf, true, true);
}
inline CLI::Validator nonNegative() {
  return finiteIn(0, kInf, false, true);
}

} // namespace femxdem::apps
