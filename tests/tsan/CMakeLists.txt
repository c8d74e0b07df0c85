# ThreadSanitizer runs of the kernel tests (DUALMAP_TSAN=ON, clang; docs/hardening.md). The
# kernel test sources of tests/ are compiled against a library of just the kernels and what
# they use (host/core, host/vk for the availability check), so a TSan build stays small.
# The ctest entries run the OpenMP and serial cases: OpenMP through clang's libomp with its
# Archer tool (OMP_TOOL_LIBRARIES), which tells TSan about libomp's barriers, and
# tools/sanitizer/tsan.supp, which ignores the mutex calls libomp makes itself (its one false
# report; the file says why). tsan_canary_* prove those settings still report races in our
# loops. Debian's libtbb is not instrumented, so TBB cases give false reports and are not
# registered (run `build-tsan/tests/tsan/tsan_mesh --gtest_filter=*tbb*` to see them).
find_package(GTest REQUIRED)
file(GLOB TSAN_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cpp
     ${PROJECT_SOURCE_DIR}/host/core/*.cpp ${PROJECT_SOURCE_DIR}/host/vk/*.cpp)
add_library(dualmap_tsan_kernels STATIC ${TSAN_LIB_SOURCES})
target_include_directories(dualmap_tsan_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dualmap_tsan_kernels PUBLIC TBB::tbb OpenMP::OpenMP_CXX Eigen3::Eigen
                      Threads::Threads ${CMAKE_DL_LIBS})
dualmap_target_options(dualmap_tsan_kernels)
find_library(DUALMAP_ARCHER archer HINTS /usr/lib/llvm-14/lib)
# Reports name functions and files only with llvm-symbolizer (tsan_canary_* look for the file).
find_program(DUALMAP_LLVM_SYMBOLIZER llvm-symbolizer HINTS /usr/lib/llvm-14/bin)
if(NOT DUALMAP_ARCHER OR NOT DUALMAP_LLVM_SYMBOLIZER)
  message(FATAL_ERROR "DUALMAP_TSAN needs libarcher (libomp-14-dev) and llvm-symbolizer (llvm-14): "
                      "run tools/setup.sh")
endif()
string(JOIN " " DUALMAP_TSAN_OPTIONS halt_on_error=1 second_deadlock_stack=1
       external_symbolizer_path=${DUALMAP_LLVM_SYMBOLIZER}
       suppressions=${PROJECT_SOURCE_DIR}/tools/sanitizer/tsan.supp)
set(DUALMAP_TSAN_ENV "TSAN_OPTIONS=${DUALMAP_TSAN_OPTIONS}" "OMP_TOOL_LIBRARIES=${DUALMAP_ARCHER}")
foreach(name mesh normals planarity octree_keys)
  add_executable(tsan_${name} ${PROJECT_SOURCE_DIR}/tests/${name}_test.cpp)
  target_include_directories(tsan_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(tsan_${name} PRIVATE DUALMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             DUALMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(tsan_${name} PRIVATE dualmap_tsan_kernels GTest::gtest_main)
  dualmap_target_options(tsan_${name})
  add_test(NAME tsan_${name}_openmp COMMAND tsan_${name} --gtest_filter=*/openmp*:*/serial*)
  set_tests_properties(tsan_${name}_openmp PROPERTIES ENVIRONMENT "${DUALMAP_TSAN_ENV}")
endforeach()
# The check of the check: deliberately racy OpenMP loops (tsan_race_canary.cpp) must be reported,
# under the same environment, with the race's first access in that file; the clean loop must not.
add_executable(tsan_race_canary tsan_race_canary.cpp)
target_link_libraries(tsan_race_canary PRIVATE dualmap_tsan_kernels)
dualmap_target_options(tsan_race_canary)
string(CONCAT DUALMAP_TSAN_RACE_REPORT "WARNING: ThreadSanitizer: data race[^\n]*\n"
       "  [A-Za-z ]+ of size [0-9]+ at [^\n]*\n    #0 [^\n]*tests/tsan/tsan_race_canary\\.cpp")
foreach(case shared neighbour blocks)
  add_test(NAME tsan_canary_${case} COMMAND tsan_race_canary ${case})
  set_tests_properties(tsan_canary_${case} PROPERTIES ENVIRONMENT "${DUALMAP_TSAN_ENV}"
                       PASS_REGULAR_EXPRESSION "${DUALMAP_TSAN_RACE_REPORT}")
endforeach()
add_test(NAME tsan_canary_clean COMMAND tsan_race_canary clean)
set_tests_properties(tsan_canary_clean PROPERTIES ENVIRONMENT "${DUALMAP_TSAN_ENV}"
                     FAIL_REGULAR_EXPRESSION "ThreadSanitizer")
# Cupec's Alg. 1 pipeline (host/seg/cupec/grow_pipeline.hpp: two threads handing segments over)
# on OpenMP: the Cupec sources but segment_cupec's entry points (cupec.cpp and
# cupec_options.cpp, which need the rest of the host library).
file(GLOB TSAN_CUPEC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/seg/cupec/*.cpp)
list(FILTER TSAN_CUPEC_SOURCES EXCLUDE REGEX "/cupec(_options)?\\.cpp$")
add_executable(tsan_cupec_pipeline tsan_cupec_pipeline.cpp ${TSAN_CUPEC_SOURCES})
target_include_directories(tsan_cupec_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(tsan_cupec_pipeline PRIVATE dualmap_tsan_kernels GTest::gtest_main)
dualmap_target_options(tsan_cupec_pipeline)
# MomentLanes (state.hpp) passes 32-byte vectors between always-inline functions of one file:
# clang's note that such an argument's ABI differs without AVX concerns no call across files.
target_compile_options(tsan_cupec_pipeline PRIVATE -Wno-psabi)
add_test(NAME tsan_cupec_pipeline_openmp COMMAND tsan_cupec_pipeline)
set_tests_properties(tsan_cupec_pipeline_openmp PROPERTIES ENVIRONMENT "${DUALMAP_TSAN_ENV}")
add_custom_target(tsan_tests DEPENDS tsan_mesh tsan_normals tsan_planarity tsan_octree_keys
                  tsan_race_canary tsan_cupec_pipeline)
