# Sanitizer and fuzzer builds (docs/ARCHITECTURE.md, "Checking it").
#
# FLOCKBOX_SANITIZE=ON: the whole project and its test suite with AddressSanitizer + UBSan (any
#   compiler that supports them; scripts/sanitize.sh configures it as <build>/asan with g++).
# FLOCKBOX_FUZZ=ON: clang's libFuzzer targets under fuzz/ (scenario loader, sweep-spec reader), with
#   ASan + UBSan and coverage on every library they link (scripts/fuzz.sh, <build>/fuzz).
# The main build registers both as ctest tests (labels `sanitize` and `fuzz`), so the README's test
# command runs them.
option(FLOCKBOX_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(FLOCKBOX_FUZZ "Build the libFuzzer targets (clang only)" OFF)

set(FLOCKBOX_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
if(FLOCKBOX_SANITIZE)
  add_compile_options(${FLOCKBOX_SANITIZER_FLAGS})
  add_link_options(${FLOCKBOX_SANITIZER_FLAGS})
endif()
if(FLOCKBOX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FLOCKBOX_FUZZ needs clang++ (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(${FLOCKBOX_SANITIZER_FLAGS} -fsanitize=fuzzer-no-link)
  add_link_options(${FLOCKBOX_SANITIZER_FLAGS})
endif()

# In the main build only: one ctest test per checker, each a full sub-build in the build folder.
function(flockbox_sanitizer_tests)
  if(FLOCKBOX_SANITIZE OR FLOCKBOX_FUZZ)
    return()
  endif()
  # The ASan + UBSan CI set (scripts/sanitize.sh ci; the whole suite does not fit CI's budget, docs/ARCHITECTURE.md).
  add_test(NAME Sanitize.AsanUbsanSuite
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/sanitize.sh ${PROJECT_BINARY_DIR}/asan ci)
  # It builds with 2 jobs and runs 2 executables at a time: alone, so it does not compete with the suite.
  set_tests_properties(Sanitize.AsanUbsanSuite PROPERTIES LABELS "sanitize" TIMEOUT 3600 RUN_SERIAL TRUE)
  find_program(FLOCKBOX_CLANGXX NAMES clang++ clang++-14)
  if(FLOCKBOX_CLANGXX)
    add_test(NAME Fuzz.ScenarioLoaderAndSweepSpec
             COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh ${PROJECT_BINARY_DIR}/fuzz 30)
    set_tests_properties(Fuzz.ScenarioLoaderAndSweepSpec PROPERTIES LABELS "fuzz" TIMEOUT 1800 RUN_SERIAL TRUE)
  endif()
endfunction()
