# Interoperability with another DDS vendor: skein-cyclone-peer, a Cyclone DDS C program built with
# Cyclone's idlc from idl/skein.idl, and dds.interop (tests/dds/test_interop.py), which reads a
# realtime swarm with it and forges a state. Needs Debian's cyclonedds-dev (.ci/setup-deps).
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "Cyclone DDS not found (apt install cyclonedds-dev): dds.interop will fail")
  add_test(NAME dds.interop COMMAND ${CMAKE_COMMAND} -E echo
    "dds.interop needs Cyclone DDS: apt install cyclonedds-dev, then reconfigure")
  set_tests_properties(dds.interop PROPERTIES LABELS "dds;interop" WILL_FAIL TRUE)
  return()
endif()
enable_language(C)
idlc_generate(TARGET skein_cyclone_types FILES ${CMAKE_SOURCE_DIR}/idl/skein.idl)
# Debian's Cyclone keeps its security plugins out of the library path.
find_path(SKEIN_CYCLONE_SECURITY_LIB_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian NO_DEFAULT_PATH)
add_executable(skein-cyclone-peer tests/interop/cyclone_peer.c)
target_link_libraries(skein-cyclone-peer PRIVATE skein_cyclone_types CycloneDDS::ddsc m)
target_compile_options(skein-cyclone-peer PRIVATE -Wall -Wextra -Werror)
set_target_properties(skein-cyclone-peer PROPERTIES C_STANDARD 11 C_EXTENSIONS ON)
if(SKEIN_CYCLONE_SECURITY_LIB_DIR)
  target_compile_definitions(skein-cyclone-peer PRIVATE
    SKEIN_CYCLONE_SECURITY_LIB_DIR="${SKEIN_CYCLONE_SECURITY_LIB_DIR}")
endif()
skein_dds_test(interop TIMEOUT 600 LABELS interop)
set_tests_properties(dds.interop PROPERTIES ENVIRONMENT
  "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR};SKEIN_CYCLONE_PEER=$<TARGET_FILE:skein-cyclone-peer>")
