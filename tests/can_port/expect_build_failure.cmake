# Compile-fail check: building TARGET in BUILD_DIR must fail, and the compiler output must contain
# EXPECT (so the failure is the intended static_assert, not some unrelated error).
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} built, but it must be rejected by the static_assert '${EXPECT}'")
endif()
string(FIND "${out}${err}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${TARGET} failed to build, but not with '${EXPECT}':\n${out}${err}")
endif()
message(STATUS "${TARGET}: rejected as expected ('${EXPECT}')")
