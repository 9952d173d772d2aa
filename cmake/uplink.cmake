# The ground station's Crazyflie uplink: the fleet file (crazyflies.yaml), the Crazyflie client
# session, the flight plan and its checks, streaming and upload, and the safety supervisor.
target_sources(skein_config PRIVATE common/src/config/crazyflies.cc)

# A client session with one Crazyflie over any link (connect, TOCs, params, pose log, memory).
add_library(skein_crazyflie common/src/crtp/crazyflie_client.cc)
target_link_libraries(skein_crazyflie PUBLIC skein_crtp_link PRIVATE skein_cli skein_warnings)
add_library(skein::crazyflie ALIAS skein_crazyflie)

target_sources(skein_ground_lib PRIVATE ground_station/setpoint_source.cc
  ground_station/uplink_safety.cc ground_station/uplink_plan.cc ground_station/uplink.cc
  ground_station/uplink_run.cc)
target_link_libraries(skein_ground_lib PUBLIC skein_crazyflie)
skein_gtest(skein_uplink_tests LIBS skein_ground_lib skein_cfsim_lib SOURCES
  tests/uplink/fleet_config_test.cc tests/uplink/setpoint_source_test.cc
  tests/uplink/uplink_safety_test.cc tests/uplink/uplink_plan_test.cc
  tests/uplink/crazyflie_client_test.cc tests/uplink/uplink_test.cc)

# The ground station with a radio fleet and no Crazyradio plugged in: a clear error, exit 1, before
# anything is recorded or published.
add_test(NAME uplink.radio_missing COMMAND skein-ground --config
  ${CMAKE_SOURCE_DIR}/tests/data/uplink_circle.yaml --mode realtime --crazyflies
  ${CMAKE_SOURCE_DIR}/tests/data/crazyflies_radio.yaml --db ${CMAKE_BINARY_DIR}/radio_missing.db)
set_tests_properties(uplink.radio_missing PROPERTIES
  PASS_REGULAR_EXPRESSION "UAV 1 \\(cf1, radio://0/80/2M/E7E7E7E701\\): .*no Crazyradio found")
# --crazyflies flies in real time only.
add_test(NAME uplink.lockstep_refused COMMAND skein-ground --config
  ${CMAKE_SOURCE_DIR}/tests/data/uplink_circle.yaml --crazyflies
  ${CMAKE_SOURCE_DIR}/tests/data/crazyflies_circle.yaml)
set_tests_properties(uplink.lockstep_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "add --mode realtime")

# How long a poly4d upload takes per Crazyflie and for a fleet (tests/bench/README.md).
if(SKEIN_BUILD_BENCHMARKS)
  add_executable(skein-upload-bench tests/bench/upload_bench.cc)
  target_link_libraries(skein-upload-bench PRIVATE skein_crazyflie skein_cfsim_lib skein_warnings)
endif()
