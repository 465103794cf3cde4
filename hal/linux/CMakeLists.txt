# SocketCAN backend of the portable CAN port (Linux only; hal/CMakeLists.txt
# adds this folder on Linux).
add_library(sideslip_hal_linux STATIC src/socketcan_port.cpp)
target_include_directories(sideslip_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sideslip_hal_linux PUBLIC sideslip_hal)
# The backend follows the hal/ rules: no exceptions, no RTTI.
target_compile_options(sideslip_hal_linux PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sideslip_hal_linux)
add_library(sideslip::hal_linux ALIAS sideslip_hal_linux)
