if(SIDESLIP_GTEST_SOURCE_DIR)
  # Cross builds (toolchains/*-linux-*.cmake): GoogleTest built from source for the target,
  # as libgtest-dev's libraries are for the host. It defines GTest::gtest and GTest::gtest_main.
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${SIDESLIP_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# Data tests find the Stanford lap here; CI=true turns "missing" into a failure.
set(SIDESLIP_TEST_DEFINES
  SIDESLIP_STANFORD_DIR="${SIDESLIP_STANFORD_DIR}"
  SIDESLIP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Each area of the project keeps its tests in its own folder.
file(GLOB _test_areas LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(_area IN LISTS _test_areas)
  if(IS_DIRECTORY "${_area}" AND EXISTS "${_area}/CMakeLists.txt")
    add_subdirectory("${_area}")
  endif()
endforeach()
