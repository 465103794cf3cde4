# Bare-metal ECU image for qemu's MPS2 boards (toolchains/cortex-m4f.cmake, cortex-m7.cmake):
# startup + linker script + semihosting (this folder: the bare-metal platform layer) around the
# unchanged portable firmware/ application, with the replay data of cmake/CrossReplay.cmake.
#   sideslip-ecu.elf        the image with the embedded 60 s log excerpt (ctest runs it)
#   sideslip-ecu-nolog.elf  the same firmware without test data (the flash budget's figure)
#   sideslip-ecu-blend.elf, sideslip-ecu-blend-nolog.elf
#                           the same application with the Kalman/saturating blend as its
#                           estimator (main.cpp with SIDESLIP_ECU_BLEND; ecu_blend.hpp): a
#                           measured candidate for the ECU's default, not the default
include(${PROJECT_SOURCE_DIR}/cmake/CrossReplay.cmake)

if(NOT SIDESLIP_FIRMWARE_SCALAR MATCHES "^(float|double)$")
  message(FATAL_ERROR "SIDESLIP_FIRMWARE_SCALAR must be float or double (set by the toolchain)")
endif()

# Any heap reference fails the link: the wrapped names resolve to __wrap_<name>, which nobody
# defines. EIGEN_NO_MALLOC alone is only a run-time assert.
set(_no_heap_symbols malloc free calloc realloc memalign aligned_alloc posix_memalign valloc
    _malloc_r _free_r _calloc_r _realloc_r _memalign_r _sbrk _sbrk_r
    _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t)
set(SIDESLIP_NO_HEAP_LINK_OPTIONS "")
foreach(_s IN LISTS _no_heap_symbols)
  list(APPEND SIDESLIP_NO_HEAP_LINK_OPTIONS "LINKER:--wrap=${_s}")
endforeach()
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)

function(sideslip_baremetal_image name app)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${app})
  target_link_options(${name} PRIVATE -T ${_ld} ${SIDESLIP_NO_HEAP_LINK_OPTIONS}
                      LINKER:-Map=$<TARGET_FILE:${name}>.map LINKER:--print-memory-usage)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})
  sideslip_project_options(${name})
endfunction()

# The application and platform code, compiled once for both images. -fstack-usage and
# -fcallgraph-info=su write <obj>.su / <obj>.ci next to each object for scripts/firmware-budget;
# -Wstack-usage makes any function frame above 2 KiB an error under -Werror.
# Each image's objects are their own library, so that scripts/firmware-budget reads one image's
# call graph from its own CMakeFiles/<library>.dir.
function(sideslip_baremetal_app_library name)
  add_library(${name} OBJECT main.cpp startup.cpp)
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${SIDESLIP_REPLAY_DIR})
  target_link_libraries(${name} PUBLIC sideslip_firmware sideslip_core_strict
                                       sideslip_dbc_generated)
  target_compile_definitions(${name} PRIVATE SIDESLIP_FIRMWARE_SCALAR=${SIDESLIP_FIRMWARE_SCALAR})
  target_compile_options(${name} PRIVATE -fstack-usage -fcallgraph-info=su -Wstack-usage=2048)
  sideslip_project_options(${name})
endfunction()
sideslip_baremetal_app_library(sideslip_baremetal_app)
# On a car's own bus (SIDESLIP_CAR_DBC / SIDESLIP_CAR_INPUT_MAP): the generated car layout in front
# of the application; the replay data is then the lap in that layout (cmake/CrossReplay.cmake).
if(SIDESLIP_CAR_INPUT_MAP)
  sideslip_car_layout(sideslip_car_layout "${SIDESLIP_CAR_DBC}" "${SIDESLIP_CAR_INPUT_MAP}")
  target_link_libraries(sideslip_baremetal_app PUBLIC sideslip_car_layout)
endif()
# replay_calibration.hpp is generated together with the frames.
set_source_files_properties(main.cpp PROPERTIES OBJECT_DEPENDS
                            ${SIDESLIP_REPLAY_DIR}/replay_calibration.hpp)

sideslip_baremetal_image(sideslip-ecu sideslip_baremetal_app
                         ${SIDESLIP_REPLAY_DIR}/replay_frames.cpp)
sideslip_baremetal_image(sideslip-ecu-nolog sideslip_baremetal_app
                         ${SIDESLIP_REPLAY_DIR}/replay_frames_empty.cpp)

set(SIDESLIP_QEMU_COMMAND ${SIDESLIP_QEMU_SYSTEM_ARM} -M ${SIDESLIP_QEMU_MACHINE}
    -cpu ${SIDESLIP_QEMU_CPU} -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native)

# The step cost of every core estimator on this target (scripts/step-cost, docs/estimators.md):
# the ECU application's replay, each of its samples also stepped through the Kalman filter, the
# saturating smoother and the blend between markers. On the native bus layout only (on a car's
# own bus the frames would need the car layout in front).
if(NOT SIDESLIP_CAR_INPUT_MAP)
  add_executable(sideslip-step-cost step_cost.cpp startup.cpp ${SIDESLIP_REPLAY_DIR}/replay_frames.cpp)
  target_include_directories(sideslip-step-cost PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                        ${SIDESLIP_REPLAY_DIR})
  target_link_libraries(sideslip-step-cost PRIVATE sideslip_firmware sideslip_core_strict
                                                   sideslip_dbc_generated)
  target_compile_definitions(sideslip-step-cost PRIVATE
                             SIDESLIP_FIRMWARE_SCALAR=${SIDESLIP_FIRMWARE_SCALAR})
  target_link_options(sideslip-step-cost PRIVATE -T ${_ld} ${SIDESLIP_NO_HEAP_LINK_OPTIONS})
  set_target_properties(sideslip-step-cost PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})
  set_source_files_properties(step_cost.cpp PROPERTIES OBJECT_DEPENDS
                              ${SIDESLIP_REPLAY_DIR}/replay_calibration.hpp)
  sideslip_project_options(sideslip-step-cost)
  # It runs (every estimator configured, steps taken, no fault) on the first 400 frames.
  add_test(NAME baremetal.step_cost_image_runs_${SIDESLIP_FIRMWARE_SCALAR}
           COMMAND ${SIDESLIP_QEMU_COMMAND} -kernel $<TARGET_FILE:sideslip-step-cost>
                   -append frames=400)
  set_tests_properties(baremetal.step_cost_image_runs_${SIDESLIP_FIRMWARE_SCALAR} PROPERTIES
                       TIMEOUT 300 PASS_REGULAR_EXPRESSION "step-cost: estimator steps [1-9]")
  # The other estimators' outputs over the whole excerpt (other_estimators.hpp) are the x86-64
  # host's bit for bit: their digests equal the checked-in ones, which the host's
  # OtherEstimators.HostDigestsAreTheCheckedInOnes* (tests/firmware/) also equal.
  add_test(NAME baremetal.other_estimators_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
    COMMAND ${CMAKE_COMMAND}
            "-DCMD=${SIDESLIP_QEMU_COMMAND};-kernel;$<TARGET_FILE:sideslip-step-cost>;-append;frames=0"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/other_estimators_${SIDESLIP_FIRMWARE_SCALAR}.txt
            -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/cross/expected/other_estimators_${SIDESLIP_FIRMWARE_SCALAR}.txt
            "-DSTDERR_LINES=^(step-cost: estimator steps|other-estimators:)"
            -P ${SIDESLIP_RUN_AND_COMPARE})
  set_tests_properties(baremetal.other_estimators_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
                       PROPERTIES TIMEOUT 600)

  # The blend as the ECU's estimator (ecu_blend.hpp; on the native bus layout only, as above).
  sideslip_baremetal_app_library(sideslip_baremetal_blend_app)
  target_compile_definitions(sideslip_baremetal_blend_app PRIVATE SIDESLIP_ECU_BLEND=1)
  sideslip_baremetal_image(sideslip-ecu-blend sideslip_baremetal_blend_app
                           ${SIDESLIP_REPLAY_DIR}/replay_frames.cpp)
  sideslip_baremetal_image(sideslip-ecu-blend-nolog sideslip_baremetal_blend_app
                           ${SIDESLIP_REPLAY_DIR}/replay_frames_empty.cpp)
  # At 3 Gauss-Newton iterations its unquantised output over the whole excerpt is the step-cost
  # image's blend bit for bit (the checked-in digest every target and the host hold; its monitor
  # rings of 100 cells, not 400, and the application around it change no bit on this excerpt:
  # the rings' NIS clamp follows their capacity, docs/cross-builds.md). The step-cost image
  # runs the core's Kalman defaults; the blend image the file's [kalman], which for
  # vehicles/ferrari_250lm.toml states the defaults (another file could fail this test only).
  set(_ref3 ${CMAKE_CURRENT_BINARY_DIR}/ecu_blend_3_iterations_${SIDESLIP_FIRMWARE_SCALAR}.txt)
  file(STRINGS ${PROJECT_SOURCE_DIR}/tests/cross/expected/other_estimators_${SIDESLIP_FIRMWARE_SCALAR}.txt
       _blend_line REGEX "^other-estimators: blend digest [0-9]+$")
  if(NOT _blend_line)
    message(FATAL_ERROR "no blend digest line in other_estimators_${SIDESLIP_FIRMWARE_SCALAR}.txt")
  endif()
  string(REPLACE "other-estimators: " "ecu-blend: " _blend_line "${_blend_line}")
  file(WRITE ${_ref3} "ecu-blend: gauss-newton iterations 3\n${_blend_line}\n")
  add_test(NAME baremetal.ecu_blend_3_iterations_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
    COMMAND ${CMAKE_COMMAND}
            "-DCMD=${SIDESLIP_QEMU_COMMAND};-kernel;$<TARGET_FILE:sideslip-ecu-blend>;-append;iterations=3"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_blend_3_${SIDESLIP_FIRMWARE_SCALAR}.txt
            -DREFERENCE=${_ref3} "-DSTDERR_LINES=^ecu-blend:" -P ${SIDESLIP_RUN_AND_COMPARE})
  # At the image's own iterations (kEcuBlendIterations): the digest the host computes
  # (OtherEstimators.BlendEcuEstimatorIsTheCheckedInOne*, tests/firmware/).
  add_test(NAME baremetal.ecu_blend_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
    COMMAND ${CMAKE_COMMAND} "-DCMD=${SIDESLIP_QEMU_COMMAND};-kernel;$<TARGET_FILE:sideslip-ecu-blend>"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_blend_${SIDESLIP_FIRMWARE_SCALAR}.txt
            -DREFERENCE=${PROJECT_SOURCE_DIR}/tests/cross/expected/ecu_blend_${SIDESLIP_FIRMWARE_SCALAR}.txt
            "-DSTDERR_LINES=^ecu-blend:" -P ${SIDESLIP_RUN_AND_COMPARE})
  # Its transmitted frames equal the host's `sideslip estimate --log --estimator blend` with the
  # image's settings byte for byte (cmake/CrossReplay.cmake: host_blend_*.log).
  add_test(NAME baremetal.ecu_blend_replay_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
    COMMAND ${CMAKE_COMMAND}
            "-DCMD=${SIDESLIP_QEMU_COMMAND};-kernel;$<TARGET_FILE:sideslip-ecu-blend>"
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_blend_${SIDESLIP_FIRMWARE_SCALAR}.log
            -DREFERENCE=${SIDESLIP_REPLAY_DIR}/host_blend_${SIDESLIP_FIRMWARE_SCALAR}.log
            -P ${SIDESLIP_RUN_AND_COMPARE})
  set_tests_properties(baremetal.ecu_blend_3_iterations_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
                       baremetal.ecu_blend_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
                       baremetal.ecu_blend_replay_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
                       PROPERTIES TIMEOUT 600)
endif()
# For scripts/firmware-budget: how this build runs an image.
file(WRITE ${CMAKE_BINARY_DIR}/qemu-command.txt "${SIDESLIP_QEMU_COMMAND}\n")

# The image's output frames for the 60 s excerpt equal the x86-64 host's bit for bit
# (M4F: float vs `sideslip estimate --float`; M7: double vs double).
add_test(NAME baremetal.replay_bitexact_${SIDESLIP_FIRMWARE_SCALAR}
  COMMAND ${CMAKE_COMMAND} "-DCMD=${SIDESLIP_QEMU_COMMAND};-kernel;$<TARGET_FILE:sideslip-ecu>"
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ecu_${SIDESLIP_FIRMWARE_SCALAR}.log
          -DREFERENCE=${SIDESLIP_REPLAY_DIR}/host_${SIDESLIP_FIRMWARE_SCALAR}.log
          -P ${SIDESLIP_RUN_AND_COMPARE})
set_tests_properties(baremetal.replay_bitexact_${SIDESLIP_FIRMWARE_SCALAR} PROPERTIES TIMEOUT 600)

# Negative control of the heap trap: a program that calls malloc must fail to link with the
# same options (otherwise the trap proves nothing).
add_executable(sideslip_heap_trap_probe EXCLUDE_FROM_ALL heap_trap_probe.cpp startup.cpp
               ${SIDESLIP_REPLAY_DIR}/replay_frames_empty.cpp)
target_include_directories(sideslip_heap_trap_probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(sideslip_heap_trap_probe PRIVATE -T ${_ld} ${SIDESLIP_NO_HEAP_LINK_OPTIONS})
add_test(NAME baremetal.heap_trap_negative_control
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target sideslip_heap_trap_probe)
set_tests_properties(baremetal.heap_trap_negative_control PROPERTIES
  PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_malloc'")

# Negative control of the diff: the float and double host references differ (in a few frames:
# the output is quantised to the DBC resolution), so matching one of them is a real check.
add_test(NAME baremetal.float_and_double_references_differ
         COMMAND ${CMAKE_COMMAND} -E compare_files ${SIDESLIP_REPLAY_DIR}/host_float.log
                 ${SIDESLIP_REPLAY_DIR}/host_double.log)
set_tests_properties(baremetal.float_and_double_references_differ PROPERTIES WILL_FAIL TRUE)
