# tools/dbc/: DBC parser library, the `sideslip dbc` dump formatting, and the code generator
# that turns dbc/sideslip.dbc into the firmware's typed codec header at build time.
add_library(sideslip_dbc_parser STATIC dbc_parser.cpp dbc_format.cpp)
target_include_directories(sideslip_dbc_parser PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sideslip_dbc_parser PUBLIC fmt::fmt)
sideslip_project_options(sideslip_dbc_parser)
add_library(sideslip::dbc_parser ALIAS sideslip_dbc_parser)

add_executable(sideslip-dbcgen dbcgen.cpp)
target_link_libraries(sideslip-dbcgen PRIVATE sideslip_dbc_parser)
sideslip_project_options(sideslip-dbcgen)

# Build-time generation: the DBC is the single source of truth for IDs, layouts and scaling.
set(SIDESLIP_DBC_FILE "${PROJECT_SOURCE_DIR}/dbc/sideslip.dbc")
set(SIDESLIP_DBC_GENERATED_DIR "${CMAKE_BINARY_DIR}/generated")
set(SIDESLIP_DBC_GENERATED_HEADER "${SIDESLIP_DBC_GENERATED_DIR}/sideslip/dbc/sideslip_dbc.hpp"
    CACHE INTERNAL "Header generated from dbc/sideslip.dbc")
add_custom_command(
  OUTPUT ${SIDESLIP_DBC_GENERATED_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${SIDESLIP_DBC_GENERATED_DIR}/sideslip/dbc"
  COMMAND sideslip-dbcgen ${SIDESLIP_DBC_FILE} ${SIDESLIP_DBC_GENERATED_HEADER}
  DEPENDS sideslip-dbcgen ${SIDESLIP_DBC_FILE}
  COMMENT "Generating sideslip/dbc/sideslip_dbc.hpp from dbc/sideslip.dbc"
  VERBATIM)
add_custom_target(sideslip_dbc_generate DEPENDS ${SIDESLIP_DBC_GENERATED_HEADER})

# Header-only: firmware/ and hal/ consumers need no host library, only the generated header.
add_library(sideslip_dbc_generated INTERFACE)
target_include_directories(sideslip_dbc_generated INTERFACE ${SIDESLIP_DBC_GENERATED_DIR})
target_link_libraries(sideslip_dbc_generated INTERFACE sideslip_hal)
add_dependencies(sideslip_dbc_generated sideslip_dbc_generate)
add_library(sideslip::dbc_generated ALIAS sideslip_dbc_generated)

# Proves the generated code and the codec build as on the ECU: no exceptions, no RTTI, project
# warnings, float and double.
add_library(sideslip_dbc_generated_noexcept STATIC generated_noexcept_check.cpp)
target_link_libraries(sideslip_dbc_generated_noexcept PRIVATE sideslip_dbc_generated)
target_compile_options(sideslip_dbc_generated_noexcept PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sideslip_dbc_generated_noexcept)
