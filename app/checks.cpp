#include "checks.hpp"

#include "sortsim/core/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace sortsim::app::check {
namespace {

// "" when `text` is a number x with lo <=(<) x <= hi, else the message.
std::string number_in(const std::string& text, double lo, bool lo_open, double hi,
                      const std::string& expected) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  const bool parsed = !text.empty() && end && *end == '\0' && errno == 0 && std::isfinite(x);
  if (parsed && (lo_open ? x > lo : x >= lo) && x <= hi) return "";
  return "expected " + expected + ", found " + (parsed ? text : "'" + text + "'");
}

}  // namespace

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& s) { return number_in(s, 0.0, true, HUGE_VAL, "a number > 0"); }, "> 0",
      "positive");
}

CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& s) { return number_in(s, 0.0, false, HUGE_VAL, "a number >= 0"); }, ">= 0",
      "non_negative");
}

CLI::Validator range(double lo, double hi) {
  const std::string text =
      "a number in [" + config::format_double(lo) + ", " + config::format_double(hi) + "]";
  return CLI::Validator([lo, hi, text](std::string& s) { return number_in(s, lo, false, hi, text); },
                        "in [" + config::format_double(lo) + ", " + config::format_double(hi) + "]",
                        "range");
}

std::string joined(const std::vector<std::string>& names) {
  std::string all;
  for (const auto& c : names) all += (all.empty() ? "" : ", ") + c;
  return all;
}

CLI::Validator one_of(std::vector<std::string> choices) {
  const std::string all = joined(choices);
  return CLI::Validator(
      [choices, all](std::string& s) -> std::string {
        for (const auto& c : choices)
          if (s == c) return "";
        return "expected one of: " + all + ", found '" + s + "'";
      },
      "one of: " + all, "one_of");
}

}  // namespace sortsim::app::check
