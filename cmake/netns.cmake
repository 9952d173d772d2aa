# Multi-host without containers: swarms across Linux network namespaces joined by a bridge, DDS over
# UDPv4 (tests/netns/). Root and `ip netns` needed; otherwise the tests exit 77 (skipped).
# skein_netns_test(<name> [TIMEOUT s]): tests/netns/test_<name>.py as ctest netns.<name>, label
# netns, run serially against this build's binaries (as skein_dds_test).
function(skein_netns_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME netns.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_SOURCE_DIR}/tests/netns/test_${name}.py)
  set_tests_properties(netns.${name} PROPERTIES LABELS netns TIMEOUT ${T_TIMEOUT} RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
endfunction()
skein_netns_test(simple_discovery)
skein_netns_test(discovery_server)
