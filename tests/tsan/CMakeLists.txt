# ThreadSanitizer runs of the kernel tests (DUALMAP_TSAN=ON, clang; docs/hardening.md). The
# kernel test sources of tests/ are compiled against a library of just the kernels and what
# they use (host/core, host/vk for the availability check), so a TSan build stays small.
# The ctest entries run the OpenMP and serial cases: OpenMP through clang's libomp with its
# Archer tool (OMP_TOOL_LIBRARIES), which tells TSan about libomp's barriers. Debian's libtbb
# is not instrumented, so TBB cases give false reports and are not registered (run
# `build-tsan/tests/tsan/tsan_mesh --gtest_filter=*tbb*` to see them; docs/hardening.md).
find_package(GTest REQUIRED)
file(GLOB TSAN_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/kernels/*.cpp
     ${PROJECT_SOURCE_DIR}/host/core/*.cpp ${PROJECT_SOURCE_DIR}/host/vk/*.cpp)
add_library(dualmap_tsan_kernels STATIC ${TSAN_LIB_SOURCES})
target_include_directories(dualmap_tsan_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dualmap_tsan_kernels PUBLIC TBB::tbb OpenMP::OpenMP_CXX Eigen3::Eigen
                      Threads::Threads ${CMAKE_DL_LIBS})
dualmap_target_options(dualmap_tsan_kernels)
find_library(DUALMAP_ARCHER archer HINTS /usr/lib/llvm-14/lib)
set(DUALMAP_TSAN_ENV "TSAN_OPTIONS=halt_on_error=1 second_deadlock_stack=1"
    "OMP_TOOL_LIBRARIES=${DUALMAP_ARCHER}")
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
add_custom_target(tsan_tests DEPENDS tsan_mesh tsan_normals tsan_planarity tsan_octree_keys)
