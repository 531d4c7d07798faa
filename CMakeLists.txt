cmake_minimum_required(VERSION 3.25)
project(lvlin VERSION 0.1.0 LANGUAGES CXX)

# lvlin: launch-vehicle thrust-vector-control linear analysis.
# One library target per folder; dependencies point down only:
#   app (case requests, pipelines, reports, plots, CLI)
#    ├─> analysis (frequency response, eigen, margins, CSI) ─> lib
#    └─> linearize (trim, Jacobians) ─> models (nonlinear plant) ─> lib
# lvlin_check_layering (below) fails the configure step when a source
# includes a header of a layer it may not see.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LVLIN_WERROR "Treat compiler warnings as errors" ON)
option(LVLIN_BUILD_TESTS "Build the GoogleTest suite" ON)
# Benchmarks are for the README's performance tables, not for CI: configure
# with -DLVLIN_BUILD_BENCH=ON to build tests/bench/bench_*.
option(LVLIN_BUILD_BENCH "Build the benchmark programs" OFF)

# Sanitizers and fuzzing (README, "Fuzzing and sanitizers"; .ci/sanitize).
# LVLIN_SANITIZE builds every target with AddressSanitizer and
# UndefinedBehaviorSanitizer, any report being fatal; LVLIN_BUILD_FUZZ adds
# the libFuzzer targets of tests/fuzz/ (clang only; implies LVLIN_SANITIZE).
option(LVLIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LVLIN_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(LVLIN_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LVLIN_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(LVLIN_SANITIZE OR LVLIN_BUILD_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(lvlin_warnings INTERFACE)
# -Wno-restrict: g++ 12 raises false -Wrestrict positives inside libstdc++'s
# std::string operator+ at -O2 (GCC bug 105329); clang has no such warning.
target_compile_options(lvlin_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${LVLIN_WERROR}>:-Werror>)

# --- Dependencies: Debian 12 packages only (see README, "Setup") -----------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Boost REQUIRED COMPONENTS iostreams filesystem system)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)
find_package(Threads REQUIRED)
# OpenMPI (Debian libopenmpi-dev): the cluster entry lvlin-mpi, when present.
find_package(MPI COMPONENTS CXX QUIET)

# SuiteSparse 5.12 ships neither CMake nor pkg-config files on Debian 12.
find_path(SUITESPARSE_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(ss umfpack klu cholmod amd colamd btf camd ccolamd suitesparseconfig)
  find_library(SUITESPARSE_${ss}_LIBRARY NAMES ${ss} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${ss}_LIBRARY})
endforeach()
add_library(lvlin_suitesparse INTERFACE)
target_include_directories(lvlin_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(lvlin_suitesparse INTERFACE ${SUITESPARSE_LIBRARIES}
  LAPACK::LAPACK BLAS::BLAS)

# Helper: a library made of every .cpp in a folder (the executables' sub-
# folders cli/ and mpi/ excluded).
function(lvlin_folder_library name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "/(cli|mpi)/")
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE lvlin_warnings)
endfunction()

# Which folders' headers each folder may include (its own always).
set(LVLIN_LAYERS_lib "")
set(LVLIN_LAYERS_models "lib")
set(LVLIN_LAYERS_linearize "models;lib")
set(LVLIN_LAYERS_analysis "lib")
set(LVLIN_LAYERS_app "analysis;linearize;models;lib")
function(lvlin_check_layering dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp ${PROJECT_SOURCE_DIR}/${dir}/*.h)
  set(allowed ${dir} ${LVLIN_LAYERS_${dir}})
  foreach(src ${srcs})
    file(STRINGS ${src} includes REGEX "^#include \"(lib|models|linearize|analysis|app)/")
    foreach(line ${includes})
      string(REGEX REPLACE "^#include \"([a-z]+)/.*" "\\1" layer "${line}")
      if(NOT layer IN_LIST allowed)
        file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
        message(FATAL_ERROR "${rel}: ${line}: the ${dir}/ layer may include only ${allowed}")
      endif()
    endforeach()
  endforeach()
endfunction()
foreach(layer lib models linearize analysis app)
  lvlin_check_layering(${layer})
endforeach()

add_subdirectory(lib)
add_subdirectory(models)
add_subdirectory(linearize)
add_subdirectory(analysis)
add_subdirectory(app)

if(LVLIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LVLIN_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
