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
# Under the sanitizers, Fast DDS 2.9 itself once aborted in teardown after netem's kill -9 (an
# assertion in PDP::check_remote_participant_liveliness, with the agent's clear "netem is gone"
# already logged): the asan preset leaves label nosan out; LockstepWatch's logic is unit-tested there.
skein_dds_test(lockstep_abort TIMEOUT 900 LABELS nosan)
# Label long: minutes of flight each; the asan preset leaves them out (ctest --test-dir build-asan
# -L long runs them there).
skein_dds_test(restart TIMEOUT 900 LABELS long)
# A flood of bad samples: counted, logged at a limited rate, and no real state lost.
skein_dds_test(flood LABELS stress)
