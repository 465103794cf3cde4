# Replay data of the cross-built ECU programs (firmware/baremetal/, tests/cross/), generated at
# build time:
#   lap.log                 `sideslip convert` of the Stanford lap (host CLI, SIDESLIP_HOST_SIDESLIP)
#   excerpt.log             its first SIDESLIP_REPLAY_FRAMES frames (the embedded log)
#   replay_frames.cpp       those frames as a const C++ array (flash)
#   replay_frames_empty.cpp no frames (the image without test data, for the flash budget)
#   replay_calibration.hpp  the vehicle file as constants
#   host_double.log / host_float.log
#                           the host's output frames for the excerpt (`sideslip estimate --log
#                           excerpt.log --output-log ...` = run_ecu_offline), the bit-exact reference
#   host_blend_double.log / host_blend_float.log
#                           the same with the blend as the application's estimator, as the blend
#                           images build it (`--estimator blend --tyre-mu 1 --gn-iterations N`,
#                           N = kEcuBlendIterations of firmware/baremetal/ecu_blend.hpp); not on a
#                           car layout (the blend images are built on dbc/sideslip.dbc only)
# Cross builds have no host tools, so the host CLI is given from a host build (scripts/run-cross).
set(SIDESLIP_HOST_SIDESLIP "" CACHE FILEPATH "sideslip CLI of a host build (for cross replay data)")
set(SIDESLIP_REPLAY_FRAMES 21000 CACHE STRING
    "Frames of the converted lap embedded in the cross programs (21000 = 60 s)")
set(SIDESLIP_VEHICLE_FILE "${PROJECT_SOURCE_DIR}/vehicles/ferrari_250lm.toml")

# Missing prerequisites stop the configuration with the variable to set (never a silent skip).
if(NOT EXISTS "${SIDESLIP_STANFORD_DIR}/t.txt")
  message(FATAL_ERROR "Stanford 250 LM lap missing at '${SIDESLIP_STANFORD_DIR}' (t.txt): the "
                      "cross replay tests need it; set -DSIDESLIP_STANFORD_DIR=...")
endif()
if(NOT SIDESLIP_HOST_SIDESLIP OR NOT EXISTS "${SIDESLIP_HOST_SIDESLIP}")
  message(FATAL_ERROR "SIDESLIP_HOST_SIDESLIP='${SIDESLIP_HOST_SIDESLIP}' is not the sideslip CLI "
                      "of a host build (build it first: scripts/run-cross does)")
endif()
# tomllib needs Python >= 3.11 (Debian 12's /usr/bin/python3).
find_program(SIDESLIP_REPLAY_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SIDESLIP_REPLAY_PYTHON3 python3 REQUIRED)

set(_rd "${CMAKE_BINARY_DIR}/replay")
set(_gen "${PROJECT_SOURCE_DIR}/firmware/baremetal/gen_replay_data.py")
set(_dbc "${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc")
set(_cli "${SIDESLIP_HOST_SIDESLIP}")
file(MAKE_DIRECTORY "${_rd}")
set(SIDESLIP_REPLAY_DIR "${_rd}")

# With a car layout (SIDESLIP_CAR_DBC / SIDESLIP_CAR_INPUT_MAP) the lap is encoded in the car's
# own layout and the reference decodes it through the same input map (firmware/car_bus.hpp).
set(_layout_args "")
set(_layout_deps "")
if(SIDESLIP_CAR_INPUT_MAP)
  set(_dbc "${SIDESLIP_CAR_DBC}")
  set(_layout_args --inputs "${SIDESLIP_CAR_INPUT_MAP}")
  set(_layout_deps "${SIDESLIP_CAR_INPUT_MAP}")
endif()
add_custom_command(OUTPUT ${_rd}/lap.log
  COMMAND ${_cli} convert --dataset ${SIDESLIP_STANFORD_DIR} --dbc ${_dbc} ${_layout_args}
          --vehicle ${SIDESLIP_VEHICLE_FILE} --output ${_rd}/lap.log
  DEPENDS ${_cli} ${_dbc} ${_layout_deps} ${SIDESLIP_VEHICLE_FILE} ${SIDESLIP_STANFORD_DIR}/t.txt
  COMMENT "sideslip convert: Stanford lap -> replay/lap.log" VERBATIM)
add_custom_command(OUTPUT ${_rd}/excerpt.log ${_rd}/replay_frames.cpp ${_rd}/replay_calibration.hpp
  COMMAND ${SIDESLIP_REPLAY_PYTHON3} ${_gen} --log ${_rd}/lap.log --frames ${SIDESLIP_REPLAY_FRAMES}
          --vehicle ${SIDESLIP_VEHICLE_FILE} --excerpt ${_rd}/excerpt.log
          --cpp ${_rd}/replay_frames.cpp --header ${_rd}/replay_calibration.hpp
  DEPENDS ${_gen} ${_rd}/lap.log ${SIDESLIP_VEHICLE_FILE}
  COMMENT "Embedding the first ${SIDESLIP_REPLAY_FRAMES} frames of the lap" VERBATIM)
add_custom_command(OUTPUT ${_rd}/replay_frames_empty.cpp
  COMMAND ${SIDESLIP_REPLAY_PYTHON3} ${_gen} --empty --vehicle ${SIDESLIP_VEHICLE_FILE}
          --cpp ${_rd}/replay_frames_empty.cpp --header ${_rd}/replay_calibration_empty.hpp
  DEPENDS ${_gen} ${SIDESLIP_VEHICLE_FILE} VERBATIM)
# The blend images' settings (not on a car layout: they are built on dbc/sideslip.dbc only): their
# Gauss-Newton iterations from ecu_blend.hpp (one source) and the saturating model's default
# friction, 1.0 (core::SaturatingConfig).
if(NOT SIDESLIP_CAR_INPUT_MAP)
  file(STRINGS "${PROJECT_SOURCE_DIR}/firmware/baremetal/ecu_blend.hpp" _it
       REGEX "^constexpr int kEcuBlendIterations = [0-9]+;")
  string(REGEX MATCH "kEcuBlendIterations = ([0-9]+)" _m "${_it}")
  set(_blend_iterations "${CMAKE_MATCH_1}")
  if(NOT _blend_iterations MATCHES "^[0-9]+$")
    message(FATAL_ERROR "kEcuBlendIterations not found in firmware/baremetal/ecu_blend.hpp")
  endif()
endif()
set(_refs "")
foreach(_scalar double float)
  set(_flag "")
  if(_scalar STREQUAL "float")
    set(_flag --float)
  endif()
  add_custom_command(OUTPUT ${_rd}/host_${_scalar}.log
    COMMAND ${_cli} estimate --log ${_rd}/excerpt.log --dbc ${_dbc} ${_layout_args}
            --vehicle ${SIDESLIP_VEHICLE_FILE} ${_flag} --output ${_rd}/host_${_scalar}.csv
            --output-log ${_rd}/host_${_scalar}.log
    DEPENDS ${_cli} ${_rd}/excerpt.log ${_layout_deps}
    COMMENT "Host reference (x86-64 ${_scalar}): replay/host_${_scalar}.log" VERBATIM)
  list(APPEND _refs ${_rd}/host_${_scalar}.log)
  if(NOT SIDESLIP_CAR_INPUT_MAP)
    add_custom_command(OUTPUT ${_rd}/host_blend_${_scalar}.log
      COMMAND ${_cli} estimate --log ${_rd}/excerpt.log --dbc ${_dbc}
              --vehicle ${SIDESLIP_VEHICLE_FILE} ${_flag} --estimator blend --tyre-mu 1
              --gn-iterations ${_blend_iterations} --output ${_rd}/host_blend_${_scalar}.csv
              --output-log ${_rd}/host_blend_${_scalar}.log
      DEPENDS ${_cli} ${_rd}/excerpt.log ${PROJECT_SOURCE_DIR}/firmware/baremetal/ecu_blend.hpp
      COMMENT "Host reference of the blend (x86-64 ${_scalar}): replay/host_blend_${_scalar}.log"
      VERBATIM)
    list(APPEND _refs ${_rd}/host_blend_${_scalar}.log)
  endif()
endforeach()
add_custom_target(sideslip_replay_reference ALL
  DEPENDS ${_refs} ${_rd}/replay_frames.cpp ${_rd}/replay_frames_empty.cpp)

# The host references equal the frames checked in before the estimator refactor (issue 11), so
# each target's replay_bitexact test (target == host) also holds the target to those frames.
foreach(_scalar double float)
  if(SIDESLIP_CAR_INPUT_MAP)
    break()  # the fixture is of dbc/sideslip.dbc
  endif()
  add_test(NAME cross.host_reference_matches_fixture_${_scalar}
           COMMAND ${CMAKE_COMMAND} -E compare_files ${_rd}/host_${_scalar}.log
                   ${PROJECT_SOURCE_DIR}/tests/cross/expected/ecu_frames_${_scalar}.log)
endforeach()

# Compares a program's stdout with a host reference: cmake -P cmake/RunAndCompare.cmake.
set(SIDESLIP_RUN_AND_COMPARE "${PROJECT_SOURCE_DIR}/cmake/RunAndCompare.cmake")
