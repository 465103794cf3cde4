# ctest helper: runs CMD (a ;-list), requires exit status 0, writes its stdout to OUT and
# requires OUT to equal REFERENCE byte for byte. Prints the first differences on a mismatch.
# Usage: cmake -DCMD=... -DOUT=... -DREFERENCE=... [-DSTDERR_LINES=regex] -P RunAndCompare.cmake
# STDERR_LINES: compare instead the lines of its stderr that match the regex (a program that
# reports on stderr, as the step-cost image's semihosting console does).
if(DEFINED STDERR_LINES)
  # Filtered by file(STRINGS ... REGEX) before any list handling, so a ';', '[' or '\' in other
  # lines cannot split or merge them.
  execute_process(COMMAND ${CMD} OUTPUT_QUIET ERROR_FILE ${OUT}.stderr RESULT_VARIABLE rc
                  TIMEOUT 600)
  file(READ ${OUT}.stderr err)
  file(STRINGS ${OUT}.stderr kept REGEX "${STDERR_LINES}")
  list(JOIN kept "\n" kept)
  if(NOT kept STREQUAL "")
    string(APPEND kept "\n")
  endif()
  file(WRITE ${OUT} "${kept}")
else()
  execute_process(COMMAND ${CMD} OUTPUT_FILE ${OUT} ERROR_VARIABLE err RESULT_VARIABLE rc
                  TIMEOUT 600)
endif()
message("${err}")
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "'${CMD}' exited with '${rc}'")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${REFERENCE} RESULT_VARIABLE diff)
if(NOT diff STREQUAL "0")
  # diff (diffutils, in every Debian) names the first differing lines.
  execute_process(COMMAND diff ${REFERENCE} ${OUT} OUTPUT_VARIABLE d)
  string(SUBSTRING "${d}" 0 2000 d)
  message(FATAL_ERROR "${OUT} differs from ${REFERENCE}:\n${d}")
endif()
file(STRINGS ${OUT} got)
list(LENGTH got n_got)
message(STATUS "${OUT}: ${n_got} lines, identical to ${REFERENCE}")
