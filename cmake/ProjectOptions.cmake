# Project-wide compile options, applied per target with sideslip_project_options().
add_library(sideslip_options INTERFACE)
target_compile_options(sideslip_options INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wsign-conversion
  -ffp-contract=off)
if(SIDESLIP_WERROR)
  target_compile_options(sideslip_options INTERFACE -Werror)
endif()
if(SIDESLIP_SANITIZE)
  target_compile_options(sideslip_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sideslip_options INTERFACE -fsanitize=address,undefined)
endif()
if(SIDESLIP_FUZZ)
  # libFuzzer coverage instrumentation in every project target, so the fuzzers see the
  # branches of the libraries they call; the fuzz executables add -fsanitize=fuzzer (the
  # libFuzzer main) themselves. UBSan must abort for libFuzzer to notice it.
  target_compile_options(sideslip_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  target_link_options(sideslip_options INTERFACE -fsanitize=address,undefined)
endif()

# Third-party headers (Eigen) are included as system headers so that their
# warnings do not fail our -Werror build.
function(sideslip_project_options target)
  target_link_libraries(${target} PRIVATE sideslip_options)
endfunction()
