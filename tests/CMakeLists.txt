# Each tests/<name>_test.cpp is one GoogleTest executable test_<name>, registered with ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_library(dualmap_testutil INTERFACE)
target_include_directories(dualmap_testutil INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(dualmap_testutil INTERFACE
  DUALMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DUALMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  DUALMAP_BINARY="$<TARGET_FILE:dualmap>")
# Vulkan tests run on lavapipe (fast start-up: the loader skips the other drivers' probes).
set(DUALMAP_TEST_VK_DRIVER_FILES /usr/share/vulkan/icd.d/lvp_icd.x86_64.json CACHE STRING
    "VK_DRIVER_FILES for ctest (the ICD manifest of the Vulkan driver the tests use)")
set(DUALMAP_TEST_TARGETS)
foreach(src ${TEST_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_test$" "" name ${stem})
  add_executable(test_${name} ${src})
  list(APPEND DUALMAP_TEST_TARGETS test_${name})
  target_link_libraries(test_${name} PRIVATE dualmap_host dualmap_testutil GTest::gtest_main GTest::gmock)
  dualmap_target_options(test_${name})
  add_dependencies(test_${name} dualmap)
  # One value per property: a ';' list in ENVIRONMENT would be split into separate properties
  # by gtest_discover_tests, silently dropping VK_DRIVER_FILES.
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true"
               ENVIRONMENT_MODIFICATION "VK_DRIVER_FILES=set:${DUALMAP_TEST_VK_DRIVER_FILES}")
endforeach()
# liboctomap is a test-only dependency: the OctoMap compatibility tests link it.
find_package(octomap QUIET)
if(octomap_FOUND AND TARGET test_octree_octomap)
  target_include_directories(test_octree_octomap SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(test_octree_octomap PRIVATE ${OCTOMAP_LIBRARIES})
  target_compile_definitions(test_octree_octomap PRIVATE DUALMAP_HAVE_OCTOMAP=1)
endif()
# `cmake --build B --target dualmap_suite`: only what ctest runs (the test executables and
# build/dualmap for the CLI tests), without benchmarks or build/stress (the sanitizer build).
add_custom_target(dualmap_suite DEPENDS dualmap ${DUALMAP_TEST_TARGETS})
# gcc 12 at -O1 with -fsanitize=address,undefined warns "may be used uninitialized" inside
# libstdc++'s <regex> (std::function in _NFA states; a known false positive of the
# sanitizer instrumentation), which -Werror turns into an error. Only this file uses <regex>.
if(DUALMAP_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND TARGET test_przybylski_cli)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/przybylski_cli_test.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
