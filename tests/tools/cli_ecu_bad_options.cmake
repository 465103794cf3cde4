# sideslip-ecu refuses a configuration it cannot run before it opens the interface: exit 2 and
# the reason (no CAN interface is needed, so this runs on any host).
# Usage: cmake -DECU=sideslip-ecu -DVEHICLES=vehicles/ -P cli_ecu_bad_options.cmake
function(expect_ecu_refused label want)
  execute_process(COMMAND "${ECU}" --iface vcan0 ${ARGN}
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET TIMEOUT 60)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${want}")
    message(FATAL_ERROR "${label}: rc=${rc} err=${err}")
  endif()
  message(STATUS "${label}: refused: ${err}")
endfunction()
expect_ecu_refused("blend without a tyre mu"
                   "no \\[tyre\\] table for the saturating-tyre smoother's friction coefficient"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --estimator blend)
expect_ecu_refused("tyre mu without the blend" "options --tyre-mu / --gn-iterations: only with --estimator blend"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --tyre-mu 1)
expect_ecu_refused("blend at a lag" "configuration rejected \\(the blend transmits lag 0 only\\)"
                   --vehicle "${VEHICLES}/ferrari_250lm_nonlinear.toml" --estimator blend --lag 1)
expect_ecu_refused("fgls beyond its window" "configuration rejected \\(--lag must be < 5\\)"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --lag 5)
# Counts take decimal digits only (host/cli_count.hpp): --lag=-1 once became lag
# 18446744073709551615, --gn-iterations 010 became 8 (octal), a negative --rcvbuf was passed on.
expect_ecu_refused("lag -1" "--lag: expected a count \\(decimal digits\\), got '-1'"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --lag=-1)
expect_ecu_refused("gn-iterations 010"
                   "--gn-iterations: expected a count \\(decimal digits, no leading zero\\), got '010'"
                   --vehicle "${VEHICLES}/ferrari_250lm_nonlinear.toml" --estimator blend
                   --gn-iterations 010)
expect_ecu_refused("rcvbuf -5" "--rcvbuf: expected a count \\(decimal digits\\), got '-5'"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --rcvbuf=-5)
expect_ecu_refused("silence 0x10" "--silence-timeout-ms: expected a count \\(decimal digits\\), got '0x10'"
                   --vehicle "${VEHICLES}/ferrari_250lm.toml" --silence-timeout-ms 0x10)
