# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(graft VERSION 0.1.0 DESCRIPTION "Composing triangle meshes out of parts of other meshes" LANGUAGES CXX)

option(GRAFT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRAFT_BUILD_BENCHMARKS "Build graft_benchmarks (Google Benchmark)" ON)
option(GRAFT_BUILD_EXAMPLES "Build the example programs" ON)
option(GRAFT_WITH_TBB "Run parallel stages with oneTBB when it is found" ON)
set(GRAFT_SAMPLE_DATA_ARCHIVE "/usr/share/doc/libcgal-dev/data.tar.gz" CACHE FILEPATH
    "CGAL's data set (Debian package libcgal-demo); its meshes are extracted into the build tree")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# CGAL templates are large: -O2 without -g keeps a clean build short (see STYLE notes).
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)

find_program(GRAFT_CCACHE ccache)
if(GRAFT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${GRAFT_CCACHE}")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# CGAL's own CMake would set a Release build type and print warnings; we decide those here.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
set(GRAFT_HAVE_TBB OFF)
if(GRAFT_WITH_TBB)
  find_package(TBB CONFIG QUIET)
  if(TBB_FOUND)
    set(GRAFT_HAVE_TBB ON)
  else()
    message(STATUS "graft: oneTBB not found, parallel stages run sequentially")
  endif()
endif()

# --- graft::graft: the headers and what they need -------------------------------------------
add_library(graft INTERFACE)
add_library(graft::graft ALIAS graft)
target_include_directories(graft INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(graft INTERFACE cxx_std_17)
target_link_libraries(graft INTERFACE CGAL::CGAL Eigen3::Eigen Boost::boost)
target_compile_definitions(graft INTERFACE CGAL_EIGEN3_ENABLED)
if(GRAFT_HAVE_TBB)
  target_link_libraries(graft INTERFACE TBB::tbb TBB::tbbmalloc)
  target_compile_definitions(graft INTERFACE CGAL_LINKED_WITH_TBB NOMINMAX)
endif()

# --- graft::instances: the heavy templates compiled once for graft::SurfaceMesh --------------
add_library(graft_instances STATIC
  src/instances/mesh_report.cpp
  src/instances/read_mesh.cpp
  src/instances/selection.cpp
  src/instances/transform_mesh.cpp
  src/instances/registration.cpp
  src/instances/composition.cpp
  src/instances/seam_strip.cpp
  src/instances/geodesics.cpp
  src/instances/cutting.cpp
  src/instances/snapping.cpp
  src/applications/database.cpp
  src/applications/repair.cpp
  src/applications/rim_patch.cpp
  src/applications/scene.cpp
  src/applications/scene_check.cpp
  src/render.cpp)
add_library(graft::instances ALIAS graft_instances)
set_target_properties(graft_instances PROPERTIES EXPORT_NAME instances POSITION_INDEPENDENT_CODE ON)
target_link_libraries(graft_instances PUBLIC graft)
target_compile_options(graft_instances PRIVATE -Wall -Wextra)
# Boost's Boykov-Kolmogorov code on an adjacency_list trips GCC 12's maybe-uninitialized
# analysis inside Boost's edge iterators (not in graft's code).
set_source_files_properties(src/instances/cutting.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

# The scene runner reads JSON (header-only nlohmann_json: its headers at compile time only).
find_package(nlohmann_json 3 REQUIRED)
target_include_directories(graft_instances PRIVATE
  $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)

# --- the graft command ------------------------------------------------------------------------
find_package(CLI11 CONFIG REQUIRED)
add_executable(graft_cli src/cli/main.cpp src/cli/commands.cpp src/cli/cut_command.cpp src/cli/snap_command.cpp
  src/cli/apps_command.cpp)
set_target_properties(graft_cli PROPERTIES OUTPUT_NAME graft RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(graft_cli PRIVATE graft_instances CLI11::CLI11 nlohmann_json::nlohmann_json)

# graft's programs (the command, the examples, the benchmarks) use oneTBB's scalable malloc in
# place of the C library's: the pipelines allocate and free many large temporary arrays, and
# glibc hands those back to the kernel, so each call pays the page faults again (about 25% of
# a snap on the 2-core VM of the README's figures). A library user chooses their own allocator.
option(GRAFT_MALLOC_PROXY "Link graft's programs with TBB::tbbmalloc_proxy" ON)
# Not with sanitizers or valgrind-style tools, which replace malloc themselves.
function(graft_use_malloc_proxy target)
  if(GRAFT_MALLOC_PROXY AND GRAFT_HAVE_TBB AND TARGET TBB::tbbmalloc_proxy
     AND NOT "${CMAKE_CXX_FLAGS} ${CMAKE_EXE_LINKER_FLAGS}" MATCHES "-fsanitize")
    # Linked although no symbol of it is referenced (it replaces malloc), and only it.
    target_link_libraries(${target} PRIVATE "-Wl,--push-state,--no-as-needed" TBB::tbbmalloc_proxy "-Wl,--pop-state")
  endif()
endfunction()
graft_use_malloc_proxy(graft_cli)
target_compile_options(graft_cli PRIVATE -Wall -Wextra)

# --- CGAL's sample meshes, extracted into the build tree --------------------------------------
set(GRAFT_SAMPLE_DATA_DIR "${PROJECT_BINARY_DIR}/data/meshes")
if(EXISTS "${GRAFT_SAMPLE_DATA_ARCHIVE}")
  add_custom_command(
    OUTPUT "${PROJECT_BINARY_DIR}/data/meshes.stamp"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${PROJECT_BINARY_DIR}/data"
    COMMAND tar -xzf "${GRAFT_SAMPLE_DATA_ARCHIVE}" -C "${PROJECT_BINARY_DIR}" data/meshes
    COMMAND ${CMAKE_COMMAND} -E touch "${PROJECT_BINARY_DIR}/data/meshes.stamp"
    DEPENDS "${GRAFT_SAMPLE_DATA_ARCHIVE}"
    COMMENT "Extracting CGAL's sample meshes into ${GRAFT_SAMPLE_DATA_DIR}"
    VERBATIM)
  add_custom_target(graft_sample_data ALL DEPENDS "${PROJECT_BINARY_DIR}/data/meshes.stamp")
elseif(GRAFT_BUILD_TESTS OR GRAFT_BUILD_EXAMPLES OR GRAFT_BUILD_BENCHMARKS)
  message(FATAL_ERROR
    "graft: CGAL's sample meshes '${GRAFT_SAMPLE_DATA_ARCHIVE}' are missing; the tests, examples "
    "and benchmarks use them. Install them with 'bash scripts/install-deps.sh' (Debian package "
    "libcgal-demo), set GRAFT_SAMPLE_DATA_ARCHIVE, or configure with -DGRAFT_BUILD_TESTS=OFF "
    "-DGRAFT_BUILD_EXAMPLES=OFF -DGRAFT_BUILD_BENCHMARKS=OFF.")
else()
  add_custom_target(graft_sample_data)
endif()

if(GRAFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAFT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(GRAFT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# --- installation and the package for find_package(graft) -------------------------------------
install(DIRECTORY include/graft DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS graft graft_instances EXPORT graftTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS graft_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT graftTargets NAMESPACE graft:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graft)
configure_package_config_file(cmake/graftConfig.cmake.in "${PROJECT_BINARY_DIR}/graftConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graft)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/graftConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/graftConfig.cmake" "${PROJECT_BINARY_DIR}/graftConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graft)
