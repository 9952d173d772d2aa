# DDS Security: the development PKI script, copied into the build dir as skein-pki (with the
# governance it signs), and the real-process tests of authentication and access control.
configure_file(${CMAKE_SOURCE_DIR}/common/tools/skein-pki ${CMAKE_BINARY_DIR}/skein-pki COPYONLY)
configure_file(${CMAKE_SOURCE_DIR}/config/security/governance.xml
  ${CMAKE_BINARY_DIR}/skein-pki-governance.xml COPYONLY)

# skein-pki itself: a CA, identities, signed files that openssl verifies, idempotent re-runs.
add_test(NAME security.pki COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
  ${CMAKE_SOURCE_DIR}/tests/launcher/test_pki.py)
set_tests_properties(security.pki PROPERTIES LABELS security TIMEOUT 300
  ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
# A secured swarm: no credentials => no data either way; agent 3's certificate cannot publish as
# agent 2; with security off the old spoof checks still hold.
skein_dds_test(security TIMEOUT 900 LABELS security)

# Participant identities in process (security off): the writer's partition names it, and a writer
# that changes partition after discovery is unknown from then on.
skein_gtest(skein_security_tests LIBS skein_dds SOURCES tests/dds/unit/participant_identity_test.cc)
