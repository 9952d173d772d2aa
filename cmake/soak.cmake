# The soak (tests/soak/soak.py): 16 agents in realtime through the launcher, watched for RSS growth,
# a trend in late ticks, lost samples and gaps in the recording. The 30-minute run is a documented
# command (tests/soak/README.md); the ctest soak.short flies 2 minutes with looser bounds that still
# catch a leak (RSS growth of any process > 5 % after a 30 s warm-up) or a stall (a gap for a live
# agent, a missed deadline trend, a process failure). Label soak; not under the sanitizers or the
# fuzz build, whose allocators and speed make RSS and deadlines meaningless.
option(SKEIN_SOAK_TEST "Add the 2-minute soak test (ctest label soak, about 3 minutes of wall time)" ON)
if(SKEIN_SOAK_TEST AND NOT SKEIN_SANITIZE AND NOT SKEIN_FUZZ)
  add_test(NAME soak.short COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/soak/soak.py
    --build ${CMAKE_BINARY_DIR} --agents 16 --minutes 2 --domain 141 --warmup-s 30 --window-s 20
    --max-rss-growth-pct 5 --max-miss-slope 20 --allow-late-start-s 2 --work ${CMAKE_BINARY_DIR}/soak_short
    --json ${CMAKE_BINARY_DIR}/soak_short/soak.json)
  set_tests_properties(soak.short PROPERTIES LABELS soak TIMEOUT 420 RUN_SERIAL TRUE)
endif()
