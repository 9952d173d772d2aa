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

foreach(t IN LISTS SKEIN_SLOW_TESTS)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY LABELS slow)
  endif()
endforeach()
foreach(t IN LISTS SKEIN_REALTIME_ONLY_UNSANITIZED)
  set_property(TEST ${t} APPEND PROPERTY LABELS nosan)
endforeach()
# Run alone: Fast DDS 2.9's secured discovery between the test's own peers (an observer and two
# unauthenticated intruders started with the swarm) fails under a second test's load. With two
# busy loops beside it, 3 of 6 runs failed here (with and without the participant-id reservation);
# alone, 8 of 9 passed (the other: netem waiting for an agent's endpoints, now recovered).
if(TEST dds.security)
  set_tests_properties(dds.security PROPERTIES RUN_SERIAL TRUE)
endif()
