# The firmware's car layout (docs/input-map.md): firmware/car_bus.hpp run on the constexpr
# firmware::CarLayout that `sideslip dbc DBC --inputs MAP --emit-car-layout` writes from an input
# map, at build time. Host builds generate it with this build's `sideslip`; cross builds with the
# host build's (SIDESLIP_HOST_SIDESLIP, as for the replay references).
#
# sideslip_car_layout(TARGET DBC MAP): an INTERFACE library whose include directory holds
# sideslip/car/car_layout.hpp; consumers get SIDESLIP_CAR_LAYOUT=1.
function(sideslip_car_layout target dbc map)
  if(TARGET sideslip)
    set(_gen "$<TARGET_FILE:sideslip>")
    set(_dep sideslip)
  elseif(SIDESLIP_HOST_SIDESLIP AND EXISTS "${SIDESLIP_HOST_SIDESLIP}")
    set(_gen "${SIDESLIP_HOST_SIDESLIP}")
    set(_dep "${SIDESLIP_HOST_SIDESLIP}")
  else()
    message(FATAL_ERROR "sideslip_car_layout(${target}): needs the host CLI to generate the layout "
                        "(a host build, or -DSIDESLIP_HOST_SIDESLIP=.../tools/sideslip)")
  endif()
  foreach(_f "${dbc}" "${map}")
    if(NOT EXISTS "${_f}")
      message(FATAL_ERROR "sideslip_car_layout(${target}): no such file: ${_f}")
    endif()
  endforeach()
  set(_dir "${CMAKE_BINARY_DIR}/generated/${target}")
  set(_hdr "${_dir}/sideslip/car/car_layout.hpp")
  get_filename_component(_name "${map}" NAME_WE)
  add_custom_command(
    OUTPUT "${_hdr}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_dir}/sideslip/car"
    COMMAND ${_gen} dbc "${dbc}" --inputs "${map}" --emit-car-layout "${_hdr}"
            --layout-name "${_name}"
    DEPENDS ${_dep} "${dbc}" "${map}"
    COMMENT "Generating the car layout ${_name} (sideslip/car/car_layout.hpp) for ${target}"
    VERBATIM)
  add_custom_target(${target}_generate DEPENDS "${_hdr}")
  add_library(${target} INTERFACE)
  target_include_directories(${target} INTERFACE "${_dir}")
  target_link_libraries(${target} INTERFACE sideslip_firmware)
  target_compile_definitions(${target} INTERFACE SIDESLIP_CAR_LAYOUT=1)
  add_dependencies(${target} ${target}_generate)
endfunction()
