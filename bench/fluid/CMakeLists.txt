# grainflow side of the fluid benchmark: bench/run fluid calls
#   bench_fluid_cavity3d N steps [pressure_tol] [momentum_tol]
add_executable(bench_fluid_cavity3d cavity3d.cpp)
target_link_libraries(bench_fluid_cavity3d PRIVATE gf_cfd)
