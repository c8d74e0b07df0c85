# Data-parallel kernels: one element function each, wrapped by serial / TBB / OpenMP loops,
# plus the Vulkan dispatch glue (kernels/vulkan/, only with DUALMAP_WITH_VULKAN).
file(GLOB KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(DUALMAP_WITH_VULKAN)
  file(GLOB KERNEL_VK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vulkan/*.cpp)
  list(APPEND KERNEL_SOURCES ${KERNEL_VK_SOURCES})
endif()
add_library(dualmap_kernels STATIC ${KERNEL_SOURCES})
target_include_directories(dualmap_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dualmap_kernels PUBLIC TBB::tbb OpenMP::OpenMP_CXX Eigen3::Eigen)
if(DUALMAP_WITH_VULKAN)
  target_compile_definitions(dualmap_kernels PUBLIC DUALMAP_HAVE_VULKAN=1)
  # Headers only: host/vk/loader.cpp opens libvulkan at run time (no loader -> clear error).
  # kernels/vulkan/ dispatches through the RAII layer in host/vk/ (library dualmap_host):
  # the two static libraries depend on each other, which CMake links as a cycle.
  target_link_libraries(dualmap_kernels PUBLIC Vulkan::Headers dualmap_spirv dualmap_host
                        ${CMAKE_DL_LIBS})
endif()
dualmap_target_options(dualmap_kernels)
# The kernels never read errno nor FP exception flags: sqrt becomes one instruction and
# branch-free selects may evaluate both sides, so the row loops vectorize
# (kernels/mesh_rows.cpp). Results are unchanged (same IEEE operations, rounding untouched).
target_compile_options(dualmap_kernels PRIVATE -fno-math-errno -fno-trapping-math)
