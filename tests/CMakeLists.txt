find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per folder: every tests/<folder>/test_<topic>.cpp is
# compiled into the program test_<folder> (build/tests/test_<folder>), so a
# new test file needs no edit here. CTest still lists every TEST under its
# own name (gtest_discover_tests): `ctest -R '^Table'`, or
# `build/tests/test_lib --gtest_filter='Table*'`, runs a subset. The
# programs share one precompiled header of GoogleTest, Eigen and the standard
# library (below), which saves a light test source 3-5 CPU-s of parsing; a
# heavy one spends its time in its own template instantiation (README,
# "Performance").
#
# Tests find shipped data through LVLIN_SOURCE_DIR and the built command
# through LVLIN_EXE (tests/utilities/paths.h); the two values are compiled
# into utilities/paths.cpp alone, so no other test object depends on where
# the checkout or the build lives.
add_library(lvlin_test_paths STATIC utilities/paths.cpp)
target_include_directories(lvlin_test_paths PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lvlin_test_paths PRIVATE lvlin_warnings)
target_compile_definitions(lvlin_test_paths PRIVATE
  LVLIN_CONFIGURED_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LVLIN_CONFIGURED_EXE="$<TARGET_FILE:lvlin>")

file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
set(test_folders "")
foreach(src ${test_srcs})
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(folder ${dir} NAME)
  list(APPEND test_folders ${folder})
  list(APPEND test_srcs_${folder} ${src})
endforeach()
list(REMOVE_DUPLICATES test_folders)
set(test_pch_owner "")
foreach(folder ${test_folders})
  set(target test_${folder})
  add_executable(${target} ${test_srcs_${folder}})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE lvlin_app lvlin_test_paths GTest::gtest_main lvlin_warnings)
  # The test programs exercise the optimised libraries; their own code is
  # set-up, reference arithmetic and assertions. -O1 (the last -O wins over
  # the build type's -O3) cuts their compile time by about a third.
  # At -O1 g++ 12 loses track of Eigen's dynamic storage and raises false
  # -Wmaybe-uninitialized positives inside DenseStorage's copy constructor.
  target_compile_options(${target} PRIVATE -O1 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  # One precompiled header, built with the first program and reused by the
  # others (same flags). utilities/paths.h is in it, so every test source
  # sees LVLIN_SOURCE_DIR and LVLIN_EXE.
  if(test_pch_owner)
    target_precompile_headers(${target} REUSE_FROM ${test_pch_owner})
  else()
    target_precompile_headers(${target} PRIVATE
      <gtest/gtest.h> <Eigen/Dense> <Eigen/SparseCore>
      <algorithm> <cmath> <complex> <cstdlib> <filesystem> <fstream> <functional>
      <limits> <numbers> <sstream> <stdexcept> <string> <vector>
      ${CMAKE_CURRENT_SOURCE_DIR}/utilities/paths.h)
    set(test_pch_owner ${target})
  endif()
  add_dependencies(${target} lvlin)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LVLIN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endforeach()

# Definitions that only one test file needs are set on that file alone
# (source-file COMPILE_DEFINITIONS), so the rest of its program is untouched.
# With MPI, the campaign tests also run lvlin-mpi on 2 local ranks.
set(test_campaigns ${CMAKE_CURRENT_SOURCE_DIR}/app/test_campaigns.cpp)
if(TARGET lvlin-mpi AND TARGET test_app AND EXISTS ${test_campaigns})
  set_property(SOURCE ${test_campaigns} APPEND PROPERTY COMPILE_DEFINITIONS
    LVLIN_MPI_EXE="$<TARGET_FILE:lvlin-mpi>" LVLIN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_app lvlin-mpi)
endif()

# Where Octave or scipy is installed, the .mat tests also load lvlin's files
# with them (the tests exist only there; libmatio checks the layout everywhere).
set(test_mat_io ${CMAKE_CURRENT_SOURCE_DIR}/lib/test_mat_io.cpp)
find_program(LVLIN_OCTAVE_CLI octave-cli)
if(LVLIN_OCTAVE_CLI AND EXISTS ${test_mat_io})
  set_property(SOURCE ${test_mat_io} APPEND PROPERTY COMPILE_DEFINITIONS
    LVLIN_OCTAVE_CLI="${LVLIN_OCTAVE_CLI}")
endif()
find_program(LVLIN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LVLIN_PYTHON3 AND EXISTS ${test_mat_io})
  execute_process(COMMAND ${LVLIN_PYTHON3} -c "import scipy.io" RESULT_VARIABLE lvlin_no_scipy
                  OUTPUT_QUIET ERROR_QUIET)
  if(lvlin_no_scipy EQUAL 0)
    set_property(SOURCE ${test_mat_io} APPEND PROPERTY COMPILE_DEFINITIONS
      LVLIN_PYTHON_SCIPY="${LVLIN_PYTHON3}")
  endif()
endif()

# Benchmarks: tests/bench/bench_<topic>.cpp becomes the program bench_<topic>
# (Google Benchmark), built but not registered with ctest.
if(LVLIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src ${bench_srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE lvlin_app lvlin_test_paths benchmark::benchmark lvlin_warnings)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    # LVLIN_SOURCE_DIR and LVLIN_EXE, as in the test programs.
    target_compile_options(${name} PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/utilities/paths.h)
    add_dependencies(${name} lvlin)
  endforeach()
endif()
