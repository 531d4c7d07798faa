lvlin_folder_library(lvlin_models ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvlin_models PUBLIC lvlin_lib)
