# libFuzzer targets (DUALMAP_FUZZ=ON, clang only): one fuzz_<parser> executable per reader, plus
# fuzz_make_corpus, which writes their seed corpora. tools/fuzz.sh builds, seeds and runs them.
# The targets link a library of just the parsers' folders (core, io, sim and the back-end
# loop), so a fuzz build compiles a fraction of dualmap.
file(GLOB FUZZ_PARSER_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/host/core/*.cpp ${PROJECT_SOURCE_DIR}/host/io/*.cpp
     ${PROJECT_SOURCE_DIR}/host/sim/*.cpp ${PROJECT_SOURCE_DIR}/kernels/backend.cpp)
add_library(dualmap_fuzz_parsers STATIC ${FUZZ_PARSER_SOURCES})
target_include_directories(dualmap_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dualmap_fuzz_parsers PUBLIC embree TBB::tbb OpenMP::OpenMP_CXX Eigen3::Eigen
                      nlohmann_json::nlohmann_json liblzf::liblzf PNG::PNG Threads::Threads)
dualmap_target_options(dualmap_fuzz_parsers)

file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dualmap_fuzz_parsers)
  dualmap_target_options(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND DUALMAP_FUZZ_TARGETS ${name})
endforeach()
add_executable(fuzz_make_corpus ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE dualmap_fuzz_parsers)
dualmap_target_options(fuzz_make_corpus)
add_custom_target(fuzz DEPENDS ${DUALMAP_FUZZ_TARGETS} fuzz_make_corpus)
