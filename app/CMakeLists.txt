# The application layer: case-file requests, the pipelines (run, analyze,
# sweep, Monte Carlo), reports, plots and the `lvlin` command (app/cli/).
lvlin_folder_library(lvlin_app ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvlin_app PUBLIC lvlin_analysis lvlin_linearize lvlin_models lvlin_lib
  Boost::iostreams Boost::filesystem Boost::system)

# The `lvlin` command: one source per subcommand.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(lvlin ${cli_srcs})
target_link_libraries(lvlin PRIVATE lvlin_app CLI11::CLI11 lvlin_warnings)
set_target_properties(lvlin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The MPI entry (app/mpi/): `mpirun -n N lvlin-mpi montecarlo ...`.
if(MPI_CXX_FOUND)
  add_executable(lvlin-mpi ${CMAKE_CURRENT_SOURCE_DIR}/mpi/lvlin_mpi.cpp)
  target_link_libraries(lvlin-mpi PRIVATE lvlin_app MPI::MPI_CXX CLI11::CLI11 lvlin_warnings)
  set_target_properties(lvlin-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
