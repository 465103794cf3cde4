// Fuzzer of the Vector BLF and ASC readers: any input is read or rejected with a LogParseError
// (BLF: naming a byte offset inside the input; ASC: a line number) -- no crash, no hang, no
// other exception. Frames read are well formed (length within the frame kind's maximum).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "canlog/vector_log.hpp"

namespace {

void check(const sideslip::canlog::ReadResult& r) {
  for (const sideslip::canlog::LogFrame& f : r.frames) {
    const unsigned max = f.timed.frame.fd ? 64U : 8U;
    if (f.timed.frame.len > max) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)sideslip::canlog::detect_log_format(bytes);
  try {
    check(sideslip::canlog::read_blf(bytes, "fuzz.blf"));
  } catch (const sideslip::canlog::LogParseError& e) {
    if (e.byte_offset() > size) std::abort();
  }
  try {
    check(sideslip::canlog::read_asc(bytes, "fuzz.asc"));
  } catch (const sideslip::canlog::LogParseError& e) {
    if (e.line() == 0) std::abort();
  }
  return 0;
}
