# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for the whole suite (CGAL-heavy files are slow to compile: few, not many).
add_executable(graft_tests
  test_support.cpp
  test_error_progress.cpp
  test_transform.cpp
  test_io.cpp
  test_report.cpp
  test_selection.cpp
  test_render.cpp
  test_registration.cpp
  test_composition.cpp
  test_geodesics.cpp
  test_cutting.cpp
  test_snapping.cpp
  test_snap_stages.cpp
  test_applications.cpp
  test_pipelines.cpp
  test_generic_surface_mesh.cpp
  test_generic_polyhedron.cpp)
target_link_libraries(graft_tests PRIVATE graft_instances GTest::gtest_main)
target_compile_definitions(graft_tests PRIVATE
  GRAFT_SAMPLE_DATA_DIR="${GRAFT_SAMPLE_DATA_DIR}"
  GRAFT_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
add_dependencies(graft_tests graft_sample_data)
gtest_discover_tests(graft_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)

# The command, end to end: sample meshes and broken files it generates.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:graft_cli>
  ${GRAFT_SAMPLE_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_tmp)

# The bad-input catalogue: broken files and options against every subcommand, each run under
# run_limited (exit status or signal, peak memory, a time limit).
add_executable(graft_run_limited support/run_limited.cpp)
add_test(NAME bad_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:graft_cli>
  $<TARGET_FILE:graft_run_limited> ${GRAFT_SAMPLE_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs_tmp)
set_tests_properties(bad_inputs PROPERTIES TIMEOUT 900)

# A tiny consumer project built against the installed package (find_package(graft)).
add_test(NAME consumer_package COMMAND ${CMAKE_COMMAND}
  -DGRAFT_BUILD_DIR=${PROJECT_BINARY_DIR}
  -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
  -DSAMPLE=${GRAFT_SAMPLE_DATA_DIR}/head.off
  -DGENERATOR=${CMAKE_GENERATOR}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_package PROPERTIES TIMEOUT 600)

# The papers' figures as a gallery (docs/gallery.md): every scene run, its figures asserted.
add_test(NAME gallery COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gallery_test.sh $<TARGET_FILE:graft_cli>
  ${GRAFT_SAMPLE_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gallery_tmp)
set_tests_properties(gallery PROPERTIES TIMEOUT 300)

# Every status enumerator of the headers and every subcommand's exit statuses are produced by
# a test (tests/status_coverage.txt, compared with the headers and the tests' sources).
add_test(NAME status_coverage COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DGRAFT_COMMAND=$<TARGET_FILE:graft_cli>
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_status_coverage.cmake)
