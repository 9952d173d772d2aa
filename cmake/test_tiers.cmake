# Which tests the README's test command runs (ctest --preset default, and so CI), and which the
# sanitizer stage runs (ctest --preset asan). Included last, once every test exists.
#
# Label slow: real-process tests of a minute or more each (real-time flights, the soak, restarts,
# netem's faults, the lockstep abort, Cyclone interop, containers, namespaces, the .deb). They keep
# their own labels; `ctest --preset full` (bash .ci/test --full) runs them with everything else.
# Without them the README's test command takes about 6 minutes of tests on 2 cores instead of 20.
set(SKEIN_SLOW_TESTS dds.uplink dds.restart dds.netem_faults dds.lockstep_abort dds.interop
  soak.short docker.compose_swarm package.deb netns.simple_discovery netns.discovery_server)
# Label nosan as well: real-time DDS tests the asan preset leaves out. It keeps the DDS tests of
# hostile input and of bit-exactness (dds.lockstep_bitexact, dds.bad_samples, dds.config_errors);
# the C++ of these is under the sanitizers through the unit tests, and under ASan each flies for
# minutes (`ctest --test-dir build-asan -L nosan` runs them there).
set(SKEIN_REALTIME_ONLY_UNSANITIZED dds.realtime dds.stale_and_dead dds.control_plane dds.security)
# Label nosan too: tests in which no C++ of ours runs (the Python launcher against fake processes,
# the PKI script), so a sanitized build has nothing to check there; about 100 s of the asan stage.
set(SKEIN_NO_CXX_TESTS launcher.unit security.pki)

foreach(t IN LISTS SKEIN_SLOW_TESTS)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY LABELS slow)
  endif()
endforeach()
foreach(t IN LISTS SKEIN_REALTIME_ONLY_UNSANITIZED SKEIN_NO_CXX_TESTS)
  set_property(TEST ${t} APPEND PROPERTY LABELS nosan)
endforeach()
# Run alone: its swarms share the machine with peers that fail authentication and with an
# impostor that joins mid-run. Its failures under load (3 of 6 runs with two busy loops) were
# netem rebuilding its participant for those peers, and runs too short for a joining peer to be
# discovered; both are mended (7 of 7 loaded runs passed), and it still runs alone to be safe.
if(TEST dds.security)
  set_tests_properties(dds.security PROPERTIES RUN_SERIAL TRUE)
endif()
