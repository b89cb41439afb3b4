file(GLOB FLOCKBOX_app_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FLOCKBOX_app_TESTS})
  get_filename_component(tname ${src} NAME_WE)
  flockbox_test(${tname} SOURCES ${src} DEPS flockbox_app LABELS app)
endforeach()

# MPI: the sweep's master/worker path under a real mpirun (2 ranks, oversubscribed, root allowed).
find_program(FLOCKBOX_MPIRUN NAMES mpirun mpiexec)
if(MPI_CXX_FOUND AND FLOCKBOX_MPIRUN)
  add_test(NAME SweepRunner.MpiTwoRanks
           COMMAND ${FLOCKBOX_MPIRUN} --allow-run-as-root --oversubscribe -np 2
                   $<TARGET_FILE:test_sweep_runner> --gtest_filter=SweepRunner.MpiMasterWorkerMatchesLocal)
  set_tests_properties(SweepRunner.MpiTwoRanks PROPERTIES LABELS "app;mpi" TIMEOUT 600
    ENVIRONMENT "FLOCKBOX_SOURCE_DIR=${PROJECT_SOURCE_DIR};FLOCKBOX_BINARY_DIR=${PROJECT_BINARY_DIR};OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# `flockbox eval` end to end through the command line on the quick family file (a fresh folder each time).
add_test(NAME Eval.MissionQuickCli
         COMMAND sh -c "rm -rf '${PROJECT_BINARY_DIR}/eval_quick_ctest' && '$<TARGET_FILE:flockbox>' eval '${PROJECT_SOURCE_DIR}/assets/families/mission_quick.json' --jobs 2 --out '${PROJECT_BINARY_DIR}/eval_quick_ctest'")
set_tests_properties(Eval.MissionQuickCli PROPERTIES LABELS "app;eval" TIMEOUT 300 PASS_REGULAR_EXPRESSION "\\| all \\| flockbox \\|")

# `flockbox eval` under a real mpirun (2 ranks): the same results.csv as the local run, byte for byte.
if(MPI_CXX_FOUND AND FLOCKBOX_MPIRUN)
  set(_eval_dir "${PROJECT_BINARY_DIR}/eval_mpi_ctest")
  add_test(NAME Eval.MpiTwoRanksMatchesLocal
           COMMAND sh -c "rm -rf '${_eval_dir}' && '$<TARGET_FILE:flockbox>' eval '${PROJECT_SOURCE_DIR}/assets/families/mission_quick.json' --no-plots --out '${_eval_dir}/local' > /dev/null && '${FLOCKBOX_MPIRUN}' --allow-run-as-root --oversubscribe -np 2 '$<TARGET_FILE:flockbox>' eval '${PROJECT_SOURCE_DIR}/assets/families/mission_quick.json' --no-plots --out '${_eval_dir}/mpi' > /dev/null && cmp '${_eval_dir}/local/results.csv' '${_eval_dir}/mpi/results.csv'")
  set_tests_properties(Eval.MpiTwoRanksMatchesLocal PROPERTIES LABELS "app;eval;mpi" TIMEOUT 600
    ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
endif()
