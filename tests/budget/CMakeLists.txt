# scripts/firmware-budget's verdicts (exit status on a missed target) on saved measurements; the
# measurements themselves need the cross builds (scripts/run-cross).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
# Debian's python3-pytest is importable by the system interpreter (scripts/setup-deps).
find_program(SIDESLIP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_SYSTEM_PYTHON3 python3 REQUIRED)
add_test(NAME budget.firmware_budget_verdicts
         COMMAND ${SIDESLIP_SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_firmware_budget.py)
