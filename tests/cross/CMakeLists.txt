# Linux cross builds (toolchains/aarch64-linux-gnu.cmake, armv7-linux-gnueabihf.cmake): the ECU
# replay loop over the embedded 60 s excerpt, run under qemu-user, must give the x86-64 host's
# output frames bit for bit, in double and in float. Native builds have the host tools and test
# run_ecu_offline directly, so this area is for cross builds only.
if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
include(${PROJECT_SOURCE_DIR}/cmake/CrossReplay.cmake)

add_executable(ecu_replay ecu_replay_main.cpp ${SIDESLIP_REPLAY_DIR}/replay_frames.cpp)
target_include_directories(ecu_replay PRIVATE ${PROJECT_SOURCE_DIR}/firmware/baremetal
                                              ${SIDESLIP_REPLAY_DIR})
target_link_libraries(ecu_replay PRIVATE sideslip_firmware sideslip_core_strict
                                         sideslip_dbc_generated)
# On a car's own bus (SIDESLIP_CAR_DBC / SIDESLIP_CAR_INPUT_MAP) the replay data are the lap in
# that layout (cmake/CrossReplay.cmake): the replay loop then runs it through the car layout.
if(SIDESLIP_CAR_INPUT_MAP)
  if(NOT TARGET sideslip_car_layout)
    sideslip_car_layout(sideslip_car_layout "${SIDESLIP_CAR_DBC}" "${SIDESLIP_CAR_INPUT_MAP}")
  endif()
  target_link_libraries(ecu_replay PRIVATE sideslip_car_layout)
endif()
target_compile_options(ecu_replay PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(ecu_replay)
set_source_files_properties(ecu_replay_main.cpp PROPERTIES OBJECT_DEPENDS
                            ${SIDESLIP_REPLAY_DIR}/replay_calibration.hpp)

foreach(_scalar double float)
  add_test(NAME cross.replay_bitexact_${_scalar}
    COMMAND ${CMAKE_COMMAND}
            "-DCMD=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:ecu_replay>;${_scalar}"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_${_scalar}.log
            -DREFERENCE=${SIDESLIP_REPLAY_DIR}/host_${_scalar}.log
            -P ${SIDESLIP_RUN_AND_COMPARE})
  set_tests_properties(cross.replay_bitexact_${_scalar} PROPERTIES LABELS cross TIMEOUT 600)
  # The ECU's unquantised output and the estimators it does not run, on the same replay's
  # samples: their digests are the x86-64 host's and the bare-metal images'.
  if(NOT SIDESLIP_CAR_INPUT_MAP)
    add_test(NAME cross.other_estimators_bitexact_${_scalar}
      COMMAND ${CMAKE_COMMAND}
              "-DCMD=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:ecu_replay>;${_scalar};others"
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/other_estimators_${_scalar}.txt
              -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/cross/expected/other_estimators_${_scalar}.txt
              -P ${SIDESLIP_RUN_AND_COMPARE})
    set_tests_properties(cross.other_estimators_bitexact_${_scalar} PROPERTIES LABELS cross
                         TIMEOUT 600)
    # The blend as the application's estimator: the bare-metal blend images' and the host's.
    add_test(NAME cross.ecu_blend_bitexact_${_scalar}
      COMMAND ${CMAKE_COMMAND}
              "-DCMD=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:ecu_replay>;${_scalar};blend"
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_blend_${_scalar}.txt
              -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/cross/expected/ecu_blend_${_scalar}.txt
              -P ${SIDESLIP_RUN_AND_COMPARE})
    set_tests_properties(cross.ecu_blend_bitexact_${_scalar} PROPERTIES LABELS cross TIMEOUT 600)
  endif()
endforeach()
