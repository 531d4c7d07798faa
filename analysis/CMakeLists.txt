lvlin_folder_library(lvlin_analysis ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvlin_analysis PUBLIC lvlin_linearize lvlin_models lvlin_lib
  Boost::iostreams Boost::filesystem Boost::system)

# The `lvlin` command: subcommands analyze, run, check, simulate, bench.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(lvlin ${cli_srcs})
target_link_libraries(lvlin PRIVATE lvlin_analysis CLI11::CLI11 lvlin_warnings)
set_target_properties(lvlin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
