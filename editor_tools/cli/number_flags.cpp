#include "number_flags.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mapping_json.h"  // in_quotes

namespace romface::cli {
namespace {

std::string real_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// Digits with an optional leading '-', nothing else.
bool plain_integer(const std::string& text) {
  const std::size_t first = !text.empty() && text[0] == '-' ? 1 : 0;
  return text.size() > first && text.find_first_not_of("0123456789", first) == std::string::npos;
}

// A decimal number: digits, at most one '.', an exponent; no hex, inf or nan.
bool plain_real(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789.eE+-") == std::string::npos &&
         text.find_first_of("0123456789") != std::string::npos;
}

}  // namespace

CLI::Option* whole_number(CLI::Option* option, long long min, long long max) {
  const std::string range = std::to_string(min) + " to " + std::to_string(max);
  option->transform(CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        if (!plain_integer(text))
          return pipeline::in_quotes(text) + " is not a whole number (expected " + range + ")";
        errno = 0;
        const long long value = std::strtoll(text.c_str(), nullptr, 10);
        if (errno == ERANGE || value < min || value > max)
          return text + " is out of range: expected a whole number from " + range;
        text = std::to_string(value);  // "010" is ten, not CLI11's octal eight
        return std::string();
      },
      std::to_string(min) + ".." + std::to_string(max)));
  return option;
}

CLI::Option* real_number(CLI::Option* option, double min, double max, bool above_min) {
  const std::string range = (above_min ? "above " + real_text(min) + " and at most "
                                       : "from " + real_text(min) + " to ") +
                            real_text(max);
  option->check(CLI::Validator(
      [min, max, above_min, range](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = plain_real(text) ? std::strtod(text.c_str(), &end) : 0.0;
        if (!end || end != text.c_str() + text.size())
          return pipeline::in_quotes(text) + " is not a number (expected one " + range + ")";
        if (!std::isfinite(value) || value > max || value < min || (above_min && value == min))
          return text + " is out of range: expected a number " + range;
        return std::string();
      },
      (above_min ? ">" : "") + real_text(min) + ".." + real_text(max)));
  return option;
}

CLI::Option* port_number(CLI::Option* option, bool any_port) {
  return whole_number(option, any_port ? 0 : 1, 65535);
}

}  // namespace romface::cli
