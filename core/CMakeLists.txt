# core/: header-only estimator library (no heap, no exceptions, no RTTI).
add_library(sideslip_core INTERFACE)
target_include_directories(sideslip_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(sideslip_core SYSTEM INTERFACE ${EIGEN3_INCLUDE_DIR})
target_compile_definitions(sideslip_core INTERFACE EIGEN_MPL2_ONLY)
# Eigen's NEON packets on aarch64 multiply-add with the fused instruction (vfmaq, under
# __ARM_FEATURE_FMA) whatever -ffp-contract says, so the saturating smoother's bits differed from
# every other target's there (cross.other_estimators_bitexact_*, 24 Dec 2026). Without Eigen's
# vectorisation the aarch64 build computes what x86-64, armv7 and both bare-metal targets do
# (core/types.hpp stops a build that vectorises with FMA anyway). It also changes Eigen's
# alignment, so every translation unit must see it: it is on the interface of the core, the only
# way any target here gets Eigen.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  target_compile_definitions(sideslip_core INTERFACE EIGEN_DONT_VECTORIZE)
endif()
add_library(sideslip::core ALIAS sideslip_core)

# For code that must never allocate (firmware, the zero-allocation test):
# EIGEN_NO_MALLOC turns any Eigen heap allocation into an assert. Host tests
# that build dense references link plain sideslip_core instead.
add_library(sideslip_core_strict INTERFACE)
target_link_libraries(sideslip_core_strict INTERFACE sideslip_core)
target_compile_definitions(sideslip_core_strict INTERFACE EIGEN_NO_MALLOC)

# Proves core/ compiles without exceptions and RTTI (as on the ECU).
add_library(sideslip_core_noexcept STATIC core_noexcept_check.cpp)
target_link_libraries(sideslip_core_noexcept PRIVATE sideslip_core_strict)
target_compile_options(sideslip_core_noexcept PRIVATE -fno-exceptions -fno-rtti)
sideslip_project_options(sideslip_core_noexcept)
