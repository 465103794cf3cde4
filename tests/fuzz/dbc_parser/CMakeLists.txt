# fuzz_dbc_parser: arbitrary bytes into the DBC parser and both dump formats.
# Run: build/fuzz/tests/fuzz/dbc_parser/fuzz_dbc_parser -max_total_time=60 \
#        tests/fuzz/dbc_parser/corpus   (copy the corpus first to keep the checked-in one small)
if(NOT SIDESLIP_FUZZ OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  return()
endif()
find_package(fmt REQUIRED)
# The parser sources are compiled into the fuzzer so they carry its coverage instrumentation.
add_executable(fuzz_dbc_parser fuzz_dbc_parser.cpp
                               ${PROJECT_SOURCE_DIR}/tools/dbc/dbc_parser.cpp
                               ${PROJECT_SOURCE_DIR}/tools/dbc/dbc_format.cpp)
target_include_directories(fuzz_dbc_parser PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(fuzz_dbc_parser PRIVATE fmt::fmt)
target_compile_options(fuzz_dbc_parser PRIVATE -fsanitize=fuzzer,address,undefined
                                               -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(fuzz_dbc_parser PRIVATE -fsanitize=fuzzer,address,undefined)
sideslip_project_options(fuzz_dbc_parser)
