lvlin_folder_library(lvlin_lib ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(lvlin_lib PUBLIC LVLIN_VERSION="${PROJECT_VERSION}")
# zlib: lib/mat5_layout.cpp inflates compressed .mat variables to check their layout.
find_package(ZLIB REQUIRED)
target_link_libraries(lvlin_lib PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json PkgConfig::MATIO ZLIB::ZLIB lvlin_suitesparse Threads::Threads)
