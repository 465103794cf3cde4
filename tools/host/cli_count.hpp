// A CLI11 check for options that hold a count or an index (std::size_t): only decimal digits.
// CLI11 2.1 converts an unsigned option with strtoull(..., base 0), so "--window=-1" became
// 18446744073709551615, "010" became 8 (octal) and "0x10" 16; the check runs on the text
// before that conversion and names what was given.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace sideslip::host {

inline CLI::Validator decimal_count() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty()) return "expected a count (decimal digits), got nothing";
        for (const char c : text) {
          if (c < '0' || c > '9') return "expected a count (decimal digits), got '" + text + "'";
        }
        // Leading zeros would read as octal: "010" is refused rather than taken for 8.
        if (text.size() > 1 && text[0] == '0') {
          return "expected a count (decimal digits, no leading zero), got '" + text + "'";
        }
        // Past 2^64 - 1 strtoull saturates: the value used would not be the one given.
        const std::string max = "18446744073709551615";
        if (text.size() > max.size() || (text.size() == max.size() && text > max)) {
          return "expected a count up to 2^64 - 1, got '" + text + "'";
        }
        return std::string();
      },
      std::string());  // no description: --help stays as it is
}

// For every numeric option (CLI11 type FLOAT, INT or UINT): a value that is empty or written in
// hexadecimal is refused, naming what was given. CLI11 2.1 took "" as "not given" (--speed-mps ""
// ran the default, --json "" wrote nothing) and read floats with strtod, so "0x10" was 16 and
// "0x1p-1" 0.5, where drive files and counts refuse hexadecimal.
inline CLI::Validator decimal_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty()) return "expected a number, got an empty value";
        if (text.find_first_of("xX") != std::string::npos) {
          return "expected a decimal number, got '" + text + "'";
        }
        // The whole text a number ("0.8abc" was CLI11's "Value 0.8abc not in range").
        char* end = nullptr;
        (void)std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') {
          return "expected a decimal number, got '" + text + "'";
        }
        return std::string();
      },
      std::string());  // no description: --help stays as it is
}

// A finite number in [lo, hi] (CLI11's Range lets NaN through).
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
          return "expected a number in [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "], got '" + text + "'";
        }
        return std::string();
      },
      std::string());
}

// decimal_number() on every numeric option of app and its subcommands, at any depth, and on
// every other option that takes a value a refusal of the empty one (--json "" wrote no JSON).
inline void check_numeric_options(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    if (o->get_type_size() == 0) continue;  // a flag
    // "FLOAT", or "FLOAT:FLOAT in [0.5 - 2]" once a Range (which reads hex with strtold) adds
    // its description: the type is the part before the first ':'.
    const std::string full = o->get_type_name();
    const std::string type = full.substr(0, full.find(':'));
    if (type == "FLOAT" || type == "INT" || type == "UINT") {
      o->check(decimal_number());
    } else {
      o->check(CLI::Validator(
          [](std::string& text) {
            return text.empty() ? std::string("expected a value, got an empty one") : std::string();
          },
          std::string()));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    check_numeric_options(*sub);
  }
}

}  // namespace sideslip::host
