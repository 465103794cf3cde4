// Errors raised by host tools for bad input: each names what and where.
#pragma once

#include <stdexcept>
#include <string>

namespace sideslip::host {

// A problem with an input file: message is "FILE:LINE: what" (LINE 0 = whole file).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command that declined to act on valid input (e.g. `calibrate` on a drive
// that cannot be fitted safely): the CLI exits 1 with the reason, nothing written.
class Refusal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sideslip::host
