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
  target_link_libraries(${target} PRIVATE lvlin_analysis GTest::gtest_main lvlin_warnings)
  target_compile_definitions(${target} PRIVATE
    LVLIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LVLIN_EXE="$<TARGET_FILE:lvlin>")
  add_dependencies(${target} lvlin)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "LVLIN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endforeach()
