// A CLI11 check for options that hold a count or an index (std::size_t): only decimal digits.
// CLI11 2.1 converts an unsigned option with strtoull(..., base 0), so "--window=-1" became
// 18446744073709551615, "010" became 8 (octal) and "0x10" 16; the check runs on the text
// before that conversion and names what was given.
#pragma once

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
        return std::string();
      },
      std::string());  // no description: --help stays as it is
}

}  // namespace sideslip::host
