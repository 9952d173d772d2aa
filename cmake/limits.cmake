# Input limits and bad input at every boundary (config/README.md "Limits"): the loader's limits,
# the same refusal in every process, a read-only `skein-ground export`, and the removal of stale
# Fast DDS shared-memory files.

# Stale Fast DDS SHM files of killed processes (skein/dds/shm_cleanup.h).
target_sources(skein_dds PRIVATE common/src/dds/shm_cleanup.cc)

# Unit tests.
target_sources(skein_tests PRIVATE tests/config/limits_test.cc)
target_sources(skein_ground_tests PRIVATE tests/ground/export_input_test.cc)
target_sources(skein_dds_tests PRIVATE tests/dds/unit/shm_cleanup_test.cc)

# Every process refuses the bad scenarios of tests/data/limits_bad_*.yaml at load time with the same
# message (exit 2, before any DDS set-up), and gets past loading tests/data/limits_good_edge.yaml;
# `skein-ground export` refuses non-recordings and leaves them unchanged.
add_test(NAME cli.limits_all_processes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/cli/limits_cli_test.py
    --data ${CMAKE_SOURCE_DIR}/tests/data
    --sim $<TARGET_FILE:skein-sim> --analyze $<TARGET_FILE:skein-analyze>
    --agent $<TARGET_FILE:skein-agent> --netem $<TARGET_FILE:skein-netem>
    --ground $<TARGET_FILE:skein-ground>)
set_tests_properties(cli.limits_all_processes PROPERTIES TIMEOUT 300)
