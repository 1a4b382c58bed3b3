# grainflow coupling benchmark: bench/run coupling calls
#   gf_bench_coupling PACKING.csv [--warmup N] [--intervals N] [--smoothing-intervals N]
add_executable(gf_bench_coupling gf_bench_coupling.cpp)
target_link_libraries(gf_bench_coupling PRIVATE gf_coupling)
set_target_properties(gf_bench_coupling PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
