# dualmap_target_options(TARGET): the warning and floating-point flags every target of ours uses.
function(dualmap_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror
    # Keep a*b+c unfused so serial, TBB, OpenMP and GLSL (precise) round alike.
    -ffp-contract=off
    # clang (fuzz and TSan builds): the kernels use & on bools on purpose (branch-free, as GLSL).
    $<$<CXX_COMPILER_ID:Clang>:-Wno-bitwise-instead-of-logical -Wno-unknown-pragmas -Wno-unused-function>)
  if(DUALMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(DUALMAP_FUZZ)  # coverage for libFuzzer everywhere; the fuzz_* executables add -fsanitize=fuzzer
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(DUALMAP_TSAN)
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()
