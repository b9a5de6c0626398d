# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(select_part select_part.cpp)
target_link_libraries(select_part PRIVATE graft_instances)
set_target_properties(select_part PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(quickstart quickstart.cpp)
target_link_libraries(quickstart PRIVATE graft_instances)
set_target_properties(quickstart PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(compose_models compose_models.cpp)
target_link_libraries(compose_models PRIVATE graft_instances)
set_target_properties(compose_models PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(snap_puppet snap_puppet.cpp)
target_link_libraries(snap_puppet PRIVATE graft_instances)
target_include_directories(snap_puppet PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(snap_puppet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(fill_hole fill_hole.cpp)
target_link_libraries(fill_hole PRIVATE graft_instances)
target_include_directories(fill_hole PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(fill_hole PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

graft_use_malloc_proxy(select_part)
graft_use_malloc_proxy(quickstart)
graft_use_malloc_proxy(compose_models)
graft_use_malloc_proxy(snap_puppet)
graft_use_malloc_proxy(fill_hole)

# The examples run as tests too, so that the README's code keeps working.
if(GRAFT_BUILD_TESTS)
  add_test(NAME example_quickstart COMMAND quickstart ${GRAFT_SAMPLE_DATA_DIR}/camel.off ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME example_select_part COMMAND select_part ${GRAFT_SAMPLE_DATA_DIR}/camel.off
    ${CMAKE_CURRENT_BINARY_DIR}/select_part)
  add_test(NAME example_compose_models COMMAND compose_models ${GRAFT_SAMPLE_DATA_DIR}/cow.off
    ${GRAFT_SAMPLE_DATA_DIR}/bull.off ${CMAKE_CURRENT_BINARY_DIR}/compose_models)
  add_test(NAME example_snap_puppet COMMAND snap_puppet ${GRAFT_SAMPLE_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/snap_puppet)
  add_test(NAME example_fill_hole COMMAND fill_hole ${GRAFT_SAMPLE_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fill_hole)
  set_tests_properties(example_fill_hole PROPERTIES PASS_REGULAR_EXPRESSION "chosen: cow_copy.*closed, 1 component.*zipped to its rim.*wrote .*filled.png" FAIL_REGULAR_EXPRESSION "flawed")
  set_tests_properties(example_snap_puppet PROPERTIES PASS_REGULAR_EXPRESSION "closed, 1 component.*wrote .*puppet.png.*flawed .merge_flawed.: .* 11 pairs of crossing faces")
  set_tests_properties(example_compose_models PROPERTIES PASS_REGULAR_EXPRESSION "closed, 1 component.*wrote .*composed.png")
  set_tests_properties(example_quickstart PROPERTIES PASS_REGULAR_EXPRESSION "head faces; wrote .*moved.ply")
  set_tests_properties(example_select_part PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*selection.ply and .*selection.png")
endif()
