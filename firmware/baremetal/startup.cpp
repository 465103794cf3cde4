// Cortex-M startup for the qemu MPS2 boards (mps2-an386 = M4F, mps2-an500 = M7): vector table,
// reset handler (FPU on, .data copy, .bss zero, stack painted for the high-water mark, static
// constructors, then app_main()), fault handlers that report over semihosting and exit non-zero.
// Built with -nostartfiles: there is no crt0, this file is it.
#include <cstdint>

#include "semihosting.hpp"
#include "startup.hpp"

extern "C" {
// Linker script symbols (mps2.ld).
extern std::uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _sstack[], _estack[];
extern void (*sideslip_init_array_start[])();
extern void (*sideslip_init_array_end[])();
[[noreturn]] void Reset_Handler();
[[noreturn]] void HardFault_Handler();
[[noreturn]] void Default_Handler();
// newlib's __libc_init_array (not used here) would want these; defined empty as -nostartfiles
// drops crti/crtn.
void _init() {}
void _fini() {}
}

namespace {
constexpr std::uint32_t kStackPaint = 0xC5C5C5C5U;

struct VectorTable {
  const void* initial_sp;
  void (*handlers[15])();
};
}  // namespace

extern "C" __attribute__((section(".isr_vector"), used)) const VectorTable g_vector_table = {
    _estack,
    {
        Reset_Handler, Default_Handler, HardFault_Handler,  // reset, NMI, HardFault
        Default_Handler, Default_Handler, Default_Handler,  // MemManage, BusFault, UsageFault
        nullptr, nullptr, nullptr, nullptr,                 // reserved
        Default_Handler, Default_Handler, nullptr,          // SVCall, DebugMonitor, reserved
        Default_Handler, Default_Handler,                   // PendSV, SysTick
    }};

namespace sideslip::baremetal {

std::uint32_t stack_high_water_bytes() {
  const std::uint32_t* p = _sstack;
  while (p < _estack && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(_estack) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(_estack) -
                                    reinterpret_cast<std::uintptr_t>(_sstack));
}

}  // namespace sideslip::baremetal

extern "C" [[noreturn]] __attribute__((noinline)) void Reset_Handler() {
  // Full access to CP10/CP11 (the FPU) before any floating-point instruction: without it the
  // first VFP instruction faults (NOCP UsageFault), on qemu as on silicon.
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);
  *cpacr = *cpacr | (0xFU << 20U);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *src = _sidata, *dst = _sdata; dst < _edata;) *dst++ = *src++;
  for (std::uint32_t* dst = _sbss; dst < _ebss;) *dst++ = 0U;
  // Paint the stack below the current frame so that the high-water mark can be read later.
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = _sstack; p < sp - 16; ++p) *p = kStackPaint;
  for (void (**f)() = sideslip_init_array_start; f < sideslip_init_array_end; ++f) (*f)();
  sideslip::baremetal::semihosting::exit(sideslip::baremetal::app_main());
}

extern "C" [[noreturn]] void HardFault_Handler() {
  sideslip::baremetal::semihosting::write_stderr("firmware: HardFault\n");
  sideslip::baremetal::semihosting::exit(3);
}

extern "C" [[noreturn]] void Default_Handler() {
  sideslip::baremetal::semihosting::write_stderr("firmware: unexpected exception\n");
  sideslip::baremetal::semihosting::exit(3);
}
