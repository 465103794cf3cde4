# sideslip-ecu: the firmware application on Linux SocketCAN (host build of the ECU).
if(TARGET sideslip_hal_linux)
  add_executable(sideslip-ecu sideslip_ecu.cpp)
  target_link_libraries(sideslip-ecu PRIVATE sideslip_host sideslip_hal_linux CLI11::CLI11)
  sideslip_project_options(sideslip-ecu)
endif()
