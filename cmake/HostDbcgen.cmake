# Cross builds (SIDESLIP_BUILD_TOOLS=OFF): the firmware's codec header is generated at build time
# from dbc/sideslip.dbc by the generator of a host build, as tools/dbc/CMakeLists.txt does in a
# host build. The generator is a host program, so a cross build cannot build it itself;
# scripts/run-cross builds it in build/cross-host first (the cross presets point here).
set(SIDESLIP_HOST_DBCGEN "" CACHE FILEPATH "sideslip-dbcgen of a host build (cross builds)")
if(NOT SIDESLIP_HOST_DBCGEN OR NOT EXISTS "${SIDESLIP_HOST_DBCGEN}")
  message(FATAL_ERROR "SIDESLIP_HOST_DBCGEN='${SIDESLIP_HOST_DBCGEN}' is not the sideslip-dbcgen "
                      "of a host build: build it first (cmake --build build/cross-host --target "
                      "sideslip-dbcgen; scripts/run-cross does) or set -DSIDESLIP_HOST_DBCGEN=...")
endif()
set(_dbc "${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc")
set(_dir "${CMAKE_BINARY_DIR}/generated")
set(SIDESLIP_DBC_GENERATED_HEADER "${_dir}/sideslip/dbc/sideslip_dbc.hpp"
    CACHE INTERNAL "Header generated from dbc/sideslip.dbc")
add_custom_command(
  OUTPUT ${SIDESLIP_DBC_GENERATED_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${_dir}/sideslip/dbc"
  COMMAND ${SIDESLIP_HOST_DBCGEN} ${_dbc} ${SIDESLIP_DBC_GENERATED_HEADER}
  DEPENDS ${SIDESLIP_HOST_DBCGEN} ${_dbc}
  COMMENT "Generating sideslip/dbc/sideslip_dbc.hpp from dbc/sideslip.dbc (host sideslip-dbcgen)"
  VERBATIM)
add_custom_target(sideslip_dbc_generate DEPENDS ${SIDESLIP_DBC_GENERATED_HEADER})
add_library(sideslip_dbc_generated INTERFACE)
target_include_directories(sideslip_dbc_generated INTERFACE ${_dir})
target_link_libraries(sideslip_dbc_generated INTERFACE sideslip_hal)
add_dependencies(sideslip_dbc_generated sideslip_dbc_generate)
