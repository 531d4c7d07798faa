# libFuzzer targets (README, "Fuzzing and sanitizers"), one per reader:
# tests/fuzz/fuzz_<reader>.cpp becomes build/tests/fuzz/fuzz_<reader>, run by
# .ci/fuzz over its seed corpus tests/fuzz/corpus/<reader>/ with the
# dictionary tests/fuzz/<reader>.dict when there is one. Built only with
# LVLIN_BUILD_FUZZ (clang; everything then carries AddressSanitizer and
# UndefinedBehaviorSanitizer, top-level CMakeLists.txt).
#
# The readers' libraries get libFuzzer's coverage instrumentation
# (-fsanitize=fuzzer-no-link); the targets link libFuzzer's main.
target_compile_options(lvlin_lib PRIVATE -fsanitize=fuzzer-no-link)
target_compile_options(lvlin_models PRIVATE -fsanitize=fuzzer-no-link)
target_compile_options(lvlin_app PRIVATE -fsanitize=fuzzer-no-link)

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lvlin_app lvlin_models lvlin_lib lvlin_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE LVLIN_FUZZ_CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
endforeach()
