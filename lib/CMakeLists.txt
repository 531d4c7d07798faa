lvlin_folder_library(lvlin_lib ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(lvlin_lib PUBLIC LVLIN_VERSION="${PROJECT_VERSION}")
target_link_libraries(lvlin_lib PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json PkgConfig::MATIO lvlin_suitesparse Threads::Threads)
