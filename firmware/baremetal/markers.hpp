#pragma once

// Marker functions around the measured regions; the instruction counter
// (scripts/firmware-budget) finds them by symbol in the qemu trace. noinline and
// externally visible so that neither the call nor its place moves.
// frame_begin/_end bracket the application's handling of one received frame (on_timer, then
// on_frame: E2E, decode, assemble and, on the cycle's last frame, step and encode); cycle_end
// is called once after every output frame and delimits the cycles (an empty region);
// step_begin/_end bracket the estimator step inside the frame region (BudgetStepMarkers).
extern "C" {
void sideslip_mark_frame_begin();
void sideslip_mark_frame_end();
void sideslip_mark_cycle_end();
void sideslip_mark_step_begin();
void sideslip_mark_step_end();
}
