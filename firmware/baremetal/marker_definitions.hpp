// The definitions of the instruction counter's marker functions (markers.hpp), for every
// bare-metal image: included by exactly one file of each (main.cpp, step_cost.cpp). A header,
// not a separate object: in the file that calls them, GCC knows which registers they leave
// alone, and the ECU image's counted instructions stay those measured so far.
#pragma once

#include "markers.hpp"

// Markers for the instruction counter: the empty asm keeps each a real, distinct function.
extern "C" {
__attribute__((noinline, used)) void sideslip_mark_frame_begin() {
  __asm__ volatile("");
}
__attribute__((noinline, used)) void sideslip_mark_frame_end() {
  __asm__ volatile("nop");
}
__attribute__((noinline, used)) void sideslip_mark_cycle_end() {
  __asm__ volatile("nop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_step_begin() {
  __asm__ volatile("nop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_step_end() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop");
}
}
