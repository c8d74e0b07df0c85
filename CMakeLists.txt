cmake_minimum_required(VERSION 3.25)
project(dualmap VERSION 0.1.0 LANGUAGES C CXX)

# dualmap: laser scans -> dual maps (planar meshes + octree occupancy map).
# Layout is fixed by the design card: kernels host shaders tests bench tools.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache, when installed, makes rebuilds of unchanged files (fresh clones, CI, worktrees) cheap.
option(DUALMAP_USE_CCACHE "Compile through ccache when it is installed" ON)
find_program(DUALMAP_CCACHE ccache)
if(DUALMAP_USE_CCACHE AND DUALMAP_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER "${DUALMAP_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${DUALMAP_CCACHE}")
endif()

option(DUALMAP_WITH_VULKAN "Build the Vulkan (lavapipe / GPU) back-end" ON)
option(DUALMAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DUALMAP_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(DUALMAP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

# --- dependencies: Debian 12 packages only (tools/setup.sh installs them) ---
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(embree 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)          # must come before glslang
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(liblzf REQUIRED)
find_package(PNG REQUIRED)
if(DUALMAP_WITH_VULKAN)
  find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
endif()

include(cmake/DualmapTarget.cmake)

add_subdirectory(shaders)
add_subdirectory(kernels)
add_subdirectory(host)
add_subdirectory(tools)
if(DUALMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DUALMAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
