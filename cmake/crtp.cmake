# CRTP codec: pure encoding and decoding of Crazyflie packets, no I/O (common/include/skein/crtp).
add_library(skein_crtp common/src/crtp/packet.cc common/src/crtp/high_level_commander.cc
  common/src/crtp/memory.cc common/src/crtp/generic_commander.cc common/src/crtp/localization.cc
  common/src/crtp/poly4d.cc)
target_include_directories(skein_crtp PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/common/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(skein_crtp PUBLIC skein_core PRIVATE $<BUILD_INTERFACE:skein_warnings>)
add_library(skein::crtp ALIAS skein_crtp)

# skein-crtp: encode a command to hex, decode hex to fields. Logic in a library (unit-tested),
# included from the source root ("common/tools/crtp_command.h").
add_library(skein_crtp_tool common/tools/crtp_command.cc)
target_include_directories(skein_crtp_tool PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skein_crtp_tool PUBLIC skein_crtp skein_cli PRIVATE skein_warnings)
add_executable(skein-crtp common/tools/skein_crtp.cc)
target_link_libraries(skein-crtp PRIVATE skein_crtp_tool skein_warnings)

skein_gtest(skein_crtp_tests LIBS skein_crtp skein_crtp_tool SOURCES tests/crtp/packet_test.cc
  tests/crtp/high_level_commander_test.cc tests/crtp/memory_test.cc
  tests/crtp/generic_commander_test.cc tests/crtp/localization_test.cc tests/crtp/poly4d_test.cc
  tests/crtp/crtp_command_test.cc)

# The binary itself: hex out, fields back, and a non-zero exit for a malformed packet.
# Expected hex: python3 struct.pack('<BBff?f', 7, 0, 0.5, 0.0, False, 2.0) after header 0x8C.
add_test(NAME crtp.cli.encode_takeoff2
  COMMAND skein-crtp encode takeoff2 --height 0.5 --duration 2)
set_tests_properties(crtp.cli.encode_takeoff2 PROPERTIES
  PASS_REGULAR_EXPRESSION "^8C07000000003F000000000000000040\n$")
add_test(NAME crtp.cli.decode_takeoff2 COMMAND skein-crtp decode 8C07000000003F000000000000000040)
set_tests_properties(crtp.cli.decode_takeoff2 PROPERTIES
  PASS_REGULAR_EXPRESSION "TAKEOFF_2.*duration=2 s")
add_test(NAME crtp.cli.decode_other_port COMMAND skein-crtp decode 2C0102)
set_tests_properties(crtp.cli.decode_other_port PROPERTIES
  PASS_REGULAR_EXPRESSION "port 2, channel 0: payload 0102")
add_test(NAME crtp.cli.decode_malformed COMMAND skein-crtp decode 8C0700)
set_tests_properties(crtp.cli.decode_malformed PROPERTIES WILL_FAIL TRUE)
add_test(NAME crtp.cli.help COMMAND skein-crtp encode takeoff2 --help)
set_tests_properties(crtp.cli.help PROPERTIES PASS_REGULAR_EXPRESSION "--height")
