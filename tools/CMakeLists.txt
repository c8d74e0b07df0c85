# The dualmap command-line program: one file per subcommand in tools/dualmap/.
file(GLOB DUALMAP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dualmap/*.cpp)
add_executable(dualmap ${DUALMAP_CLI_SOURCES})
target_link_libraries(dualmap PRIVATE dualmap_host CLI11::CLI11)
dualmap_target_options(dualmap)
# The program lives at build/dualmap (the README's quick start says so).
set_target_properties(dualmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# build/stress: the synthetic-scan stress run (docs/hardening.md); its short version is test_stress.
add_executable(stress ${CMAKE_CURRENT_SOURCE_DIR}/stress/main.cpp)
target_link_libraries(stress PRIVATE dualmap_host CLI11::CLI11)
dualmap_target_options(stress)
set_target_properties(stress PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
