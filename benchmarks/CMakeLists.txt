# SPDX-License-Identifier: GPL-3.0-or-later
find_package(benchmark REQUIRED)
# All benchmarks in one executable; each against the baseline its issue names, in the same run.
add_executable(graft_benchmarks bench_io.cpp bench_registration.cpp bench_composition.cpp bench_geodesics.cpp bench_cutting.cpp bench_snapping.cpp bench_applications.cpp bench_booleans.cpp)
target_link_libraries(graft_benchmarks PRIVATE graft_instances benchmark::benchmark_main)
target_compile_definitions(graft_benchmarks PRIVATE GRAFT_SAMPLE_DATA_DIR="${GRAFT_SAMPLE_DATA_DIR}")
target_include_directories(graft_benchmarks PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(graft_benchmarks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(graft_benchmarks graft_sample_data)
graft_use_malloc_proxy(graft_benchmarks)

# The quality scoreboard (issue 15): a seeded corpus run through the graft command, judged by
# the harness's own checks of the written files. `scripts/quality.sh` runs it whole.
add_executable(graft_quality quality/main.cpp quality/corpus.cpp quality/measure.cpp)
target_link_libraries(graft_quality PRIVATE graft_instances nlohmann_json::nlohmann_json)
target_compile_definitions(graft_quality PRIVATE GRAFT_SAMPLE_DATA_DIR="${GRAFT_SAMPLE_DATA_DIR}")
target_compile_options(graft_quality PRIVATE -Wall -Wextra)
set_target_properties(graft_quality PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(graft_quality graft_sample_data graft_cli)
graft_use_malloc_proxy(graft_quality)
if(GRAFT_BUILD_TESTS)
  # A tenth of every family, held to the floors recorded in quality/floors.txt.
  add_test(NAME quality_floor COMMAND graft_quality --every 10 --no-pictures
    --graft $<TARGET_FILE:graft_cli> --out ${PROJECT_BINARY_DIR}/quality_sample
    --floors ${CMAKE_CURRENT_SOURCE_DIR}/quality/floors.txt)
  set_tests_properties(quality_floor PROPERTIES TIMEOUT 900)
endif()
