# Pure linear analysis: frequency response, eigen table, margins, CSI.
# Depends on the foundation only (no plant, no files, no plotting).
lvlin_folder_library(lvlin_analysis ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvlin_analysis PUBLIC lvlin_lib)
