# SPDX-License-Identifier: GPL-3.0-or-later
find_package(benchmark REQUIRED)
# All benchmarks in one executable; each against the baseline its issue names, in the same run.
add_executable(graft_benchmarks bench_io.cpp bench_registration.cpp bench_composition.cpp bench_geodesics.cpp bench_cutting.cpp bench_snapping.cpp bench_applications.cpp)
target_link_libraries(graft_benchmarks PRIVATE graft_instances benchmark::benchmark_main)
target_compile_definitions(graft_benchmarks PRIVATE GRAFT_SAMPLE_DATA_DIR="${GRAFT_SAMPLE_DATA_DIR}")
target_include_directories(graft_benchmarks PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(graft_benchmarks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(graft_benchmarks graft_sample_data)
graft_use_malloc_proxy(graft_benchmarks)
