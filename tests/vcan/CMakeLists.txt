# SocketCAN backend tests.
#  socketcan_unit_test   pure frame/error-frame mapping and open() errors; runs anywhere.
#  vcan_socketcan_test   the backend on a real vcan0 (round trip, timestamps, filters,
#                        timeouts, error frames, interface deleted/re-created). ctest runs
#                        it through scripts/vcan-run, which uses the host's vcan when the
#                        kernel has one and a throw-away qemu VM otherwise; it fails (does
#                        not skip) when neither works.
if(NOT TARGET sideslip_hal_linux)
  return()
endif()

add_executable(socketcan_unit_test socketcan_unit_test.cpp)
target_link_libraries(socketcan_unit_test PRIVATE sideslip_hal_linux GTest::gtest GTest::gtest_main)
sideslip_project_options(socketcan_unit_test)
gtest_discover_tests(socketcan_unit_test DISCOVERY_MODE PRE_TEST)

add_executable(vcan_socketcan_test vcan_socketcan_test.cpp)
find_package(Threads REQUIRED)
target_link_libraries(vcan_socketcan_test PRIVATE sideslip_hal_linux GTest::gtest Threads::Threads)
sideslip_project_options(vcan_socketcan_test)
add_test(NAME vcan_socketcan
  COMMAND "${CMAKE_SOURCE_DIR}/scripts/vcan-run" -- "$<TARGET_FILE:vcan_socketcan_test>")
# vcan-run's own timeout (300 s default) fires first and says what hung.
# Natively both tests delete and re-create the host's one vcan0: never in parallel.
set_tests_properties(vcan_socketcan PROPERTIES LABELS vcan TIMEOUT 600 RESOURCE_LOCK vcan0)

# scripts/vcan-run itself: exit code, output, env, vcan0 tools, timeout, failure message.
add_test(NAME vcan_run_script
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/vcan_run_test.sh" "${CMAKE_SOURCE_DIR}")
set_tests_properties(vcan_run_script PROPERTIES LABELS vcan TIMEOUT 600 RESOURCE_LOCK vcan0)

# The converted Stanford lap through vcan into sideslip-ecu: bit-exact against
# `sideslip estimate --log`, no frame lost at log rate and at --max, latency,
# E2E faults, a silent yaw rate and vcan0 deleted/re-created (issue 4).
if(TARGET sideslip-ecu AND TARGET sideslip)
  # The same ECU built with the shipped VW MQB car layout (cmake/CarLayout.cmake), as
  # -DSIDESLIP_CAR_DBC=vehicles/can/vw_mqb.dbc -DSIDESLIP_CAR_INPUT_MAP=vehicles/can/vw_mqb.toml
  # builds sideslip-ecu.
  find_package(CLI11 REQUIRED)
  sideslip_car_layout(sideslip_car_layout_vcan_vw_mqb "${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.dbc"
                      "${CMAKE_SOURCE_DIR}/vehicles/can/vw_mqb.toml")
  add_executable(sideslip-ecu-vw-mqb ${CMAKE_SOURCE_DIR}/tools/ecu/sideslip_ecu.cpp)
  target_link_libraries(sideslip-ecu-vw-mqb PRIVATE sideslip_host sideslip_hal_linux CLI11::CLI11
                        sideslip_car_layout_vcan_vw_mqb)
  sideslip_project_options(sideslip-ecu-vw-mqb)
  # The dbc/sideslip.dbc scenarios need the ECU on that layout: sideslip-ecu, unless this build
  # gave it a car layout (SIDESLIP_CAR_INPUT_MAP); then a plain build of the same program.
  set(_own_ecu sideslip-ecu)
  if(SIDESLIP_CAR_INPUT_MAP)
    add_executable(sideslip-ecu-own-layout ${CMAKE_SOURCE_DIR}/tools/ecu/sideslip_ecu.cpp)
    target_link_libraries(sideslip-ecu-own-layout PRIVATE sideslip_host sideslip_hal_linux
                          CLI11::CLI11)
    sideslip_project_options(sideslip-ecu-own-layout)
    set(_own_ecu sideslip-ecu-own-layout)
  endif()
  add_test(NAME vcan_replay_stanford
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/replay_through_vcan.sh" "${CMAKE_SOURCE_DIR}"
            "$<TARGET_FILE:sideslip>" "$<TARGET_FILE:${_own_ecu}>"
            "${CMAKE_CURRENT_BINARY_DIR}/replay" "${SIDESLIP_STANFORD_DIR}"
            "$<TARGET_FILE:sideslip-ecu-vw-mqb>")
  set_tests_properties(vcan_replay_stanford PROPERTIES LABELS vcan TIMEOUT 1200
                       RESOURCE_LOCK vcan0)
endif()
