# SPDX-License-Identifier: GPL-3.0-or-later
# libFuzzer targets (a project of their own, built with clang by scripts/fuzz.sh):
#   fuzz_read_off, fuzz_read_obj, fuzz_read_ply, fuzz_read_stl  read_mesh_from_memory in one format
#   fuzz_selection, fuzz_transform                               the command line's parsers
#   fuzz_scene                                                   the scene checker
# Every target is built with AddressSanitizer and UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.25)
project(graft_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "graft's fuzz targets need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
find_program(GRAFT_CCACHE ccache)
if(GRAFT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${GRAFT_CCACHE}")
endif()

set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

get_filename_component(GRAFT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-O1 -g ${sanitize})
add_link_options(${sanitize})

add_library(fuzz_support STATIC "${GRAFT_ROOT}/src/instances/read_mesh.cpp"
  "${GRAFT_ROOT}/src/applications/scene_check.cpp")
target_include_directories(fuzz_support PUBLIC "${GRAFT_ROOT}/include")
target_link_libraries(fuzz_support PUBLIC CGAL::CGAL Eigen3::Eigen Boost::boost nlohmann_json::nlohmann_json)
target_compile_options(fuzz_support PUBLIC -fsanitize=fuzzer-no-link)

function(graft_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE fuzz_support)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE "${GRAFT_ROOT}/src/applications")
endfunction()
foreach(format off obj ply stl)
  graft_fuzz_target(fuzz_read_${format} fuzz_read_mesh.cpp)
  target_compile_definitions(fuzz_read_${format} PRIVATE GRAFT_FUZZ_FORMAT="${format}")
endforeach()
graft_fuzz_target(fuzz_selection fuzz_selection.cpp)
graft_fuzz_target(fuzz_transform fuzz_transform.cpp)
graft_fuzz_target(fuzz_scene fuzz_scene.cpp)
