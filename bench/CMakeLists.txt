# Each bench/<name>_bench.cpp is one Google Benchmark executable bench_<name> (not run by ctest).
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${stem})
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE dualmap_host benchmark::benchmark)
  dualmap_target_options(bench_${name})
  # Benchmarks on real scans find them here (as tests do: tests/CMakeLists.txt).
  target_compile_definitions(bench_${name} PRIVATE
    DUALMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endforeach()
# bench_octree runs OctoMap's OcTree::insertPointCloud beside ours when liboctomap is installed.
find_package(octomap QUIET)
if(octomap_FOUND AND TARGET bench_octree)
  target_include_directories(bench_octree SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(bench_octree PRIVATE ${OCTOMAP_LIBRARIES})
  target_compile_definitions(bench_octree PRIVATE DUALMAP_HAVE_OCTOMAP=1)
endif()
