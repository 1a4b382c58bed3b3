cmake_minimum_required(VERSION 3.24)
project(grainflow VERSION 0.1.0 LANGUAGES CXX)

# grainflow engine: one static library per build, the Python extension module
# and the GoogleTest executables all link it, so `pip install -e .` (which
# builds into ./build) and `ctest --test-dir build` share one compilation.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GF_BUILD_PYTHON "Build the nanobind extension module" ON)
option(GF_NATIVE "Compile for the host CPU (-march=native); off for portable builds" OFF)

# Never -ffast-math: it lets the compiler drop the NaN checks the run relies on
# to stop an unstable simulation (docs/decisions/0001-gpu-kernel-rules.md).
# -fno-math-errno and -fno-trapping-math change no computed value (sqrt is
# correctly rounded either way; NaN and Inf still propagate and isfinite() still
# sees them): they let GCC inline sqrt without the errno call and evaluate both
# sides of a select, which the vectorised DEM pair kernel needs (bench/RESULTS.md,
# dem, 2026-12-14). They must follow -fno-fast-math, which turns -fmath-errno on.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -fno-fast-math -fno-math-errno -fno-trapping-math)
if(GF_NATIVE)
  # No FMA contraction: a native build computes the same bits as a portable one
  # (docs/decisions/0002-determinism.md).
  add_compile_options(-march=native -ffp-contract=off)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(OpenMP COMPONENTS CXX)

find_path(HYPRE_INCLUDE_DIR HYPRE_struct_ls.h PATH_SUFFIXES hypre)
find_library(HYPRE_LIBRARY NAMES HYPRE)
if(NOT HYPRE_INCLUDE_DIR OR NOT HYPRE_LIBRARY)
  message(FATAL_ERROR "hypre not found: install Debian's libhypre-dev (make setup does this)")
endif()

# One static library per layer; each links only the layers above it, so the
# layering of ARCHITECTURE.md is enforced by the linker (docs/decisions/0004).
#   gf_base (core + grid + parallel) -> gf_dem -> gf_cfd -> gf_coupling -> gf_io -> gf_sim
set(GF_LAYERS base dem cfd coupling io sim)
set(GF_LAYER_DIRS_base core grid parallel)
set(GF_LAYER_DIRS_dem dem)
set(GF_LAYER_DIRS_cfd cfd)
set(GF_LAYER_DIRS_coupling coupling)
set(GF_LAYER_DIRS_io io)
set(GF_LAYER_DIRS_sim sim)
set(gf_prev "")
foreach(layer ${GF_LAYERS})
  set(srcs "")
  foreach(dir ${GF_LAYER_DIRS_${layer}})
    file(GLOB_RECURSE s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/grainflow/${dir}/*.cpp)
    list(APPEND srcs ${s})
  endforeach()
  if(srcs)
    add_library(gf_${layer} STATIC ${srcs})
  else()
    add_library(gf_${layer} INTERFACE)
  endif()
  get_target_property(kind gf_${layer} TYPE)
  if(kind STREQUAL "INTERFACE_LIBRARY")
    set(vis INTERFACE)
  else()
    set(vis PUBLIC)
  endif()
  target_include_directories(gf_${layer} ${vis} ${CMAKE_CURRENT_SOURCE_DIR}/src)
  if(gf_prev)
    target_link_libraries(gf_${layer} ${vis} ${gf_prev})
  else()
    target_include_directories(gf_${layer} ${vis} ${HYPRE_INCLUDE_DIR})
    target_link_libraries(gf_${layer} ${vis} MPI::MPI_CXX ${HYPRE_LIBRARY})
    if(OpenMP_CXX_FOUND)
      target_link_libraries(gf_${layer} ${vis} OpenMP::OpenMP_CXX)
      target_compile_definitions(gf_${layer} ${vis} GF_HAVE_OPENMP=1)
    endif()
    target_compile_definitions(gf_${layer} ${vis} GF_VERSION="${PROJECT_VERSION}")
  endif()
  set(gf_prev gf_${layer})
endforeach()
add_library(grainflow_engine INTERFACE)
target_link_libraries(grainflow_engine INTERFACE gf_sim)

if(GF_BUILD_PYTHON)
  find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  file(GLOB GF_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/grainflow/python/*.cpp)
  nanobind_add_module(_engine NB_STATIC ${GF_BINDING_SOURCES})
  target_link_libraries(_engine PRIVATE grainflow_engine)
  install(TARGETS _engine LIBRARY DESTINATION grainflow)
endif()

option(GF_BUILD_BENCH "Build the benchmark executables (bench/)" ON)
if(GF_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(GF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
