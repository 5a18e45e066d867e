// Checks of command-line values whose messages read like the scenario's errors:
//   --duration: expected a number > 0, found 0
// (CLI11's own PositiveNumber says "Value 0 not in range 0.000000 to 1797...").
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace sortsim::app::check {

CLI::Validator positive();                      // a number > 0
CLI::Validator non_negative();                  // a number >= 0
CLI::Validator range(double lo, double hi);     // a number in [lo, hi]
CLI::Validator one_of(std::vector<std::string> choices);
// "a, b, c": the names of a registry for a help text (so that it never lags behind the registry).
std::string joined(const std::vector<std::string>& names);

}  // namespace sortsim::app::check
