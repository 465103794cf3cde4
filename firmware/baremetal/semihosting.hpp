// ARM semihosting (BKPT 0xAB on M-profile): the bare-metal image's only I/O, served by qemu
// (-semihosting-config enable=on,target=native) or a debug probe.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sideslip::baremetal::semihosting {

enum Op : std::uint32_t {
  kOpen = 0x01,
  kWrite = 0x05,
  kGetCmdline = 0x15,
  kExit = 0x18,
  kExitExtended = 0x20,  // exit with a status code (semihosting 2.0, qemu >= 4)
};

// r1 is a parameter block's address or, for some operations, a plain value.
inline std::int32_t call_value(std::uint32_t op, std::uint32_t value) {
  register std::uint32_t r0 __asm__("r0") = op;
  register std::uint32_t r1 __asm__("r1") = value;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}
inline std::int32_t call(std::uint32_t op, const void* block) {
  return call_value(op, static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(block)));
}

inline std::size_t length(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

// The console as files: ":tt" opened with mode 4 ("w") is stdout, mode 8 ("a") stderr (the
// semihosting spec's convention, honoured by qemu; SYS_WRITE0 would go to qemu's stderr).
inline void write_console(std::uint32_t mode, std::int32_t* handle, const char* s) {
  if (*handle < 0) {
    const std::uint32_t args[3] = {reinterpret_cast<std::uintptr_t>(":tt"), mode, 3U};
    *handle = call(kOpen, args);
    if (*handle < 0) return;
  }
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(*handle),
                                 reinterpret_cast<std::uintptr_t>(s),
                                 static_cast<std::uint32_t>(length(s))};
  (void)call(kWrite, args);
}

inline void write_stdout(const char* s) {
  static std::int32_t handle = -1;
  write_console(4U, &handle, s);
}

inline void write_stderr(const char* s) {
  static std::int32_t handle = -1;
  write_console(8U, &handle, s);
}

// The command line given to qemu with -append (empty when none). Returns false on error.
inline bool command_line(char* buf, std::size_t size) {
  std::uint32_t args[2] = {reinterpret_cast<std::uintptr_t>(buf), static_cast<std::uint32_t>(size)};
  if (call(kGetCmdline, args) != 0) return false;
  buf[size - 1] = '\0';
  return true;
}

[[noreturn]] inline void exit(int status) {
  constexpr std::uint32_t kApplicationExit = 0x20026U;  // ADP_Stopped_ApplicationExit
  const std::uint32_t args[2] = {kApplicationExit, static_cast<std::uint32_t>(status)};
  (void)call(kExitExtended, args);
  // Hosts without SYS_EXIT_EXTENDED: plain exit reports only success/failure.
  (void)call_value(kExit, status == 0 ? kApplicationExit : 0x20023U);  // 0x20023: RunTimeError
  for (;;) {
  }
}

}  // namespace sideslip::baremetal::semihosting
