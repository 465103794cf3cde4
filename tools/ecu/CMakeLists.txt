# sideslip-ecu: the firmware application on Linux SocketCAN (host build of the ECU). With
# SIDESLIP_CAR_DBC / SIDESLIP_CAR_INPUT_MAP it runs on that car's bus (firmware/car_bus.hpp).
if(TARGET sideslip_hal_linux)
  add_executable(sideslip-ecu sideslip_ecu.cpp)
  target_link_libraries(sideslip-ecu PRIVATE sideslip_host sideslip_hal_linux CLI11::CLI11)
  sideslip_project_options(sideslip-ecu)
  if(SIDESLIP_CAR_INPUT_MAP)
    sideslip_car_layout(sideslip_car_layout "${SIDESLIP_CAR_DBC}" "${SIDESLIP_CAR_INPUT_MAP}")
    target_link_libraries(sideslip-ecu PRIVATE sideslip_car_layout)
  endif()
endif()
