# libFuzzer targets (clang, FLOCKBOX_FUZZ=ON): every input either loads or is refused with a
# ScenarioError / std::invalid_argument; anything else (a crash, a sanitizer report, another
# exception) is a finding. Run by scripts/fuzz.sh with the seed corpus of fuzz/corpus and assets/.
add_executable(fuzz_scenario_loader fuzz_scenario_loader.cpp)
target_link_libraries(fuzz_scenario_loader PRIVATE flockbox_scenario flockbox_warnings)
add_executable(fuzz_sweep_spec fuzz_sweep_spec.cpp ${PROJECT_SOURCE_DIR}/src/app/sweep_spec.cpp)
target_link_libraries(fuzz_sweep_spec PRIVATE flockbox_scenario flockbox_warnings)
foreach(t fuzz_scenario_loader fuzz_sweep_spec)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/fuzz)
endforeach()
