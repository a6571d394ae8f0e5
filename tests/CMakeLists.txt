include(GoogleTest)
add_subdirectory(core)
add_subdirectory(middleware)
add_subdirectory(runtime)
add_subdirectory(docker)
add_subdirectory(interop)
if(COOP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The experiment report script (scripts/experiment_report.py) on synthetic run folders.
add_test(NAME experiment_report_script
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_experiment_report.py)
set_tests_properties(experiment_report_script PROPERTIES LABELS scripts)
# The figures script (scripts/plot_run.py) on synthetic run folders.
add_test(NAME plot_run_script
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_plot_run.py)
set_tests_properties(plot_run_script PROPERTIES LABELS scripts)
# The real-time figures of an experiment: cyclictest's floor, the ratios and the targets'
# verdicts (scripts/experiment_realtime.py), on inputs with known answers.
add_test(NAME experiment_realtime_script
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_experiment_realtime.py)
set_tests_properties(experiment_realtime_script PROPERTIES LABELS scripts)
# The real-time targets of a run of separate nodes (scripts/realtime_targets.py), which
# scripts/test_containers.sh checks each real-time container run against.
add_test(NAME realtime_targets_script
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_realtime_targets.py)
set_tests_properties(realtime_targets_script PROPERTIES LABELS scripts)
# The run folder's declared format (scripts/run_folder.json): its Python reader, and what
# `coop run` of this build writes.
add_test(NAME run_folder_format
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_run_folder.py)
set_tests_properties(run_folder_format PROPERTIES LABELS scripts ENVIRONMENT
                                                  COOP_BUILD_DIR=${PROJECT_BINARY_DIR})
# `cmake --install` of this build, and the installed coop run from its prefix.
add_test(NAME installed_coop
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/scripts -t
                 ${PROJECT_SOURCE_DIR}/tests/scripts -p test_install.py)
set_tests_properties(installed_coop PROPERTIES LABELS scripts ENVIRONMENT
                                               COOP_BUILD_DIR=${PROJECT_BINARY_DIR})
