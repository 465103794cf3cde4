# Documentation: every relative link in the markdown files resolves, README.md stays <= 250
# lines, and the firmware-budget markers are where scripts/run-cross points
# (tests/docs/check_links.py). Host builds only: nothing to check on a cross target.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.links
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py
                 ${PROJECT_SOURCE_DIR})
# Negative control: planted defects (dangling file, anchor, image, a link out of the tree, a
# 251-line README, missing markers) must each be reported.
add_test(NAME docs.links_self_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py --self-test)
set_tests_properties(docs.links docs.links_self_test PROPERTIES LABELS docs)
