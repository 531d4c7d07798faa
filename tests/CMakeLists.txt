find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per source file: tests/<folder>/test_<topic>.cpp
# becomes test_<folder>_<topic>. Tests find shipped data through
# LVLIN_SOURCE_DIR and the built command through LVLIN_EXE.
file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${test_srcs})
  get_filename_component(topic ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(folder ${dir} NAME)
  set(target ${folder}_${topic})
  add_executable(${target} ${src})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE lvlin_app GTest::gtest_main lvlin_warnings)
  # The test programs exercise the optimised libraries; their own code is
  # set-up, reference arithmetic and assertions. -O1 (the last -O wins over
  # the build type's -O3) cuts their compile time by about a third, which
  # keeps the whole suite, build included, within budget on 2 cores.
  # At -O1 g++ 12 loses track of Eigen's dynamic storage and raises false
  # -Wmaybe-uninitialized positives inside DenseStorage's copy constructor.
  target_compile_options(${target} PRIVATE -O1 -Wno-maybe-uninitialized)
  target_compile_definitions(${target} PRIVATE
    LVLIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LVLIN_EXE="$<TARGET_FILE:lvlin>")
  add_dependencies(${target} lvlin)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LVLIN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endforeach()

# With MPI, the campaign tests also run lvlin-mpi on 2 local ranks.
if(TARGET lvlin-mpi AND TARGET app_test_campaigns)
  target_compile_definitions(app_test_campaigns PRIVATE LVLIN_MPI_EXE="$<TARGET_FILE:lvlin-mpi>"
    LVLIN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(app_test_campaigns lvlin-mpi)
endif()

# Where Octave or scipy is installed, the .mat tests also load lvlin's files
# with them (the tests exist only there; libmatio checks the layout everywhere).
find_program(LVLIN_OCTAVE_CLI octave-cli)
if(LVLIN_OCTAVE_CLI AND TARGET lib_test_mat_io)
  target_compile_definitions(lib_test_mat_io PRIVATE LVLIN_OCTAVE_CLI="${LVLIN_OCTAVE_CLI}")
endif()
find_program(LVLIN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LVLIN_PYTHON3 AND TARGET lib_test_mat_io)
  execute_process(COMMAND ${LVLIN_PYTHON3} -c "import scipy.io" RESULT_VARIABLE lvlin_no_scipy
                  OUTPUT_QUIET ERROR_QUIET)
  if(lvlin_no_scipy EQUAL 0)
    target_compile_definitions(lib_test_mat_io PRIVATE LVLIN_PYTHON_SCIPY="${LVLIN_PYTHON3}")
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
    target_link_libraries(${name} PRIVATE lvlin_app benchmark::benchmark lvlin_warnings)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
      LVLIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LVLIN_EXE="$<TARGET_FILE:lvlin>")
    add_dependencies(${name} lvlin)
  endforeach()
endif()
