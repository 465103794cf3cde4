# libFuzzer targets, one folder per area (candump/, dbc_parser/, frame_decoder/, ...).
# Does nothing unless SIDESLIP_FUZZ is ON with clang: tests/CMakeLists.txt adds this folder
# like any test area, and a fuzz-only build (SIDESLIP_BUILD_TESTS=OFF) adds it from the top.
#
# Convention for every subfolder: targets are named fuzz_<what>, are declared with
#   sideslip_add_fuzzer(fuzz_<what> SOURCES <files> LIBS <targets> CORPUS <dir>)
# and keep a small checked-in seed corpus in CORPUS. scripts/run-fuzz builds every target
# named fuzz_* and runs it from a copy of its corpus, read from
# ${CMAKE_BINARY_DIR}/fuzz-targets.txt ("name<TAB>executable<TAB>corpus" per line).
if(NOT SIDESLIP_FUZZ OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  return()
endif()

set_property(GLOBAL PROPERTY SIDESLIP_FUZZ_MANIFEST "")

function(sideslip_add_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "CORPUS" "SOURCES;LIBS")
  if(NOT name MATCHES "^fuzz_[A-Za-z0-9_]+$")
    message(FATAL_ERROR "fuzz target '${name}' must be named fuzz_<what> (scripts/run-fuzz)")
  endif()
  if(NOT arg_SOURCES OR NOT arg_CORPUS OR NOT IS_DIRECTORY "${arg_CORPUS}")
    message(FATAL_ERROR "sideslip_add_fuzzer(${name}): needs SOURCES and an existing CORPUS dir")
  endif()
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS})
  sideslip_project_options(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND_STRING PROPERTY SIDESLIP_FUZZ_MANIFEST
               "${name}\t$<TARGET_FILE:${name}>\t${arg_CORPUS}\n")
endfunction()

file(GLOB _fuzz_areas LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(_area IN LISTS _fuzz_areas)
  if(IS_DIRECTORY "${_area}" AND EXISTS "${_area}/CMakeLists.txt")
    add_subdirectory("${_area}")
  endif()
endforeach()

get_property(_manifest GLOBAL PROPERTY SIDESLIP_FUZZ_MANIFEST)
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/fuzz-targets.txt" CONTENT "${_manifest}")
