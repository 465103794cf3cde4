# hal/: the portable CAN layer (frame type, signal codec, E2E) used by firmware/
# on every target, plus platform backends (linux/: SocketCAN) in subfolders.
add_library(sideslip_hal INTERFACE)
target_include_directories(sideslip_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_library(sideslip::hal ALIAS sideslip_hal)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt")
  add_subdirectory(linux)
endif()
