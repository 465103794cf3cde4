# firmware/: the portable ECU application (no OS calls; time and CAN come
# through hal/). Header-only so that every target builds it with its own flags.
add_library(sideslip_firmware INTERFACE)
target_include_directories(sideslip_firmware INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# ecu_app.hpp includes the generated codec (sideslip/dbc/sideslip_dbc.hpp): link its target, which
# also orders the generation before any consumer compiles (defined later, in tools/dbc or
# cmake/HostDbcgen.cmake; CMake resolves the name at generation time).
target_link_libraries(sideslip_firmware INTERFACE sideslip_core sideslip_hal sideslip_dbc_generated)

# The bare-metal image (startup, linker script, semihosting) for the MPS2 boards under qemu.
if(SIDESLIP_BAREMETAL)
  add_subdirectory(baremetal)
endif()
