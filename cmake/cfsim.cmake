# The simulated Crazyflie: the log/param/TOC/link-service codec (in skein_crtp), the
# transport-free SimulatedCrazyflie with its dynamics and planner (skein_cfsim_lib), the UDP
# server binary skein-cfsim, and its tests.
target_sources(skein_crtp PRIVATE common/src/crtp/toc.cc common/src/crtp/log_protocol.cc
  common/src/crtp/param_protocol.cc common/src/crtp/link_service.cc)

add_library(skein_cfsim_lib common/tools/cfsim/dynamics.cc common/tools/cfsim/high_level_planner.cc
  common/tools/cfsim/sim_crazyflie.cc common/tools/cfsim/udp_server.cc
  common/tools/cfsim/sim_link_server.cc common/tools/cfsim/cfsim_options.cc)
target_include_directories(skein_cfsim_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skein_cfsim_lib PUBLIC skein_crtp skein_crtp_link skein_cli
  PRIVATE skein_warnings)
add_executable(skein-cfsim common/tools/cfsim/main.cc)
target_link_libraries(skein-cfsim PRIVATE skein_cfsim_lib skein_warnings)

skein_gtest(skein_cfsim_tests LIBS skein_cfsim_lib SOURCES tests/cfsim/codec_test.cc
  tests/cfsim/sim_crazyflie_test.cc tests/cfsim/flight_test.cc tests/cfsim/cfsim_options_test.cc
  tests/cfsim/dynamics_test.cc)

# The binary: help, a bad command line (exit 2), and raw CRTP over UDP to a real process (two
# drones on free ports: link service, version, log TOC and block, take-off, malformed datagrams,
# SIGTERM, the stats JSON).
add_test(NAME cfsim.help COMMAND skein-cfsim --help)
add_test(NAME cfsim.bad_positions COMMAND skein-cfsim --count 2 --initial-positions 0,0,0
  --duration 0.1)
set_tests_properties(cfsim.bad_positions PROPERTIES WILL_FAIL TRUE)
add_test(NAME cfsim.udp_smoke COMMAND ${Python3_EXECUTABLE}
  ${CMAKE_SOURCE_DIR}/tests/cfsim/udp_smoke.py $<TARGET_FILE:skein-cfsim>)
set_tests_properties(cfsim.udp_smoke PROPERTIES TIMEOUT 60 LABELS cfsim)
# Bitcraze's cflib, run from a source checkout named by $SKEIN_CFLIB_DIR at test time, connects to
# skein-cfsim over udp://, logs, sets params, uploads and flies a trajectory and streams setpoints.
# Skipped (77) when no checkout is given. Needs python3-numpy, -scipy, -usb, -yaml.
add_test(NAME cfsim.cflib_check COMMAND ${Python3_EXECUTABLE}
  ${CMAKE_SOURCE_DIR}/tests/cfsim/cflib_check.py --cfsim $<TARGET_FILE:skein-cfsim>)
set_tests_properties(cfsim.cflib_check PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 LABELS cfsim)
