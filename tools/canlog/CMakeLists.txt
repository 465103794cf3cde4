# candump, Vector ASC and BLF log readers/writers (host only: exceptions, iostream and heap
# allowed). BLF containers are zlib-compressed (Debian zlib1g-dev).
find_package(ZLIB REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)  # LogStream's reader thread
add_library(sideslip_canlog STATIC candump.cpp vector_log.cpp log_stream.cpp)
target_include_directories(sideslip_canlog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sideslip_canlog PUBLIC sideslip_hal Threads::Threads PRIVATE ZLIB::ZLIB fmt::fmt)
sideslip_project_options(sideslip_canlog)
add_library(sideslip::canlog ALIAS sideslip_canlog)

# Writes reference logs + JSON for the interop tests (python-can, can-utils).
add_executable(sideslip-canlog-selftest selftest_main.cpp)
target_link_libraries(sideslip-canlog-selftest PRIVATE sideslip_canlog)
sideslip_project_options(sideslip-canlog-selftest)
