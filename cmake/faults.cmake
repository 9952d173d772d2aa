# --- Faults: what the agents and the ground station do when netem, an agent or the ground station
# dies or restarts (README "Faults"). Included by CMakeLists.txt after the process libraries.

# Lockstep's watch on netem's clock: pure, shared by skein-agent and skein-ground.
target_sources(skein_dds PRIVATE common/src/dds/lockstep_watch.cc)
target_sources(skein_dds_tests PRIVATE tests/dds/unit/lockstep_watch_test.cc)
# A realtime agent that starts after the mission's start (restarted): where and when it rejoins.
target_sources(skein_agent_lib PRIVATE agent/rejoin.cc)
# A ground station restarted with --resume goes on recording into the same database.
target_sources(skein_ground_lib PRIVATE ground_station/resume.cc)

target_sources(skein_agent_tests PRIVATE tests/agent/rejoin_test.cc)
target_sources(skein_ground_tests PRIVATE tests/ground/resume_test.cc
  tests/ground/forged_state_test.cc)

# A forged lockstep clock for the fault tests: ClockTicks with an abort_reason, under a participant
# name of the test's choosing (the agents and the ground station must stop at once).
add_executable(skein-fault-clock tests/dds/fault_clock.cc)
target_link_libraries(skein-fault-clock PRIVATE skein_dds skein_warnings)

# Real-process fault tests (pytest; each test a DDS domain of its own, set in its module).
foreach(t lockstep_abort restart)
  add_test(NAME dds.${t} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_SOURCE_DIR}/tests/dds/test_${t}.py)
  set_tests_properties(dds.${t} PROPERTIES LABELS dds TIMEOUT 900 RUN_SERIAL TRUE
    ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()
# Under the sanitizers, Fast DDS 2.9 itself once aborted in teardown after netem's kill -9 (an
# assertion in PDP::check_remote_participant_liveliness, with the agent's clear "netem is gone"
# already logged): the asan preset leaves label nosan out; LockstepWatch's logic is unit-tested there.
set_tests_properties(dds.lockstep_abort PROPERTIES LABELS "dds;nosan")
# A flood of bad samples: counted, logged at a limited rate, and no real state lost.
add_test(NAME dds.flood COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
  ${CMAKE_SOURCE_DIR}/tests/dds/test_flood.py)
set_tests_properties(dds.flood PROPERTIES LABELS "dds;stress" TIMEOUT 600 RUN_SERIAL TRUE
  ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
