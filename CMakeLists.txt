cmake_minimum_required(VERSION 3.25)
project(skein VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SKEIN_WERROR "Treat warnings as errors" ON)
option(SKEIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SKEIN_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)

# Our own code: strict warnings. -ffp-contract=off keeps every floating-point result identical
# between the simulator and the agent processes (no FMA contraction that differs by call site).
add_library(skein_warnings INTERFACE)
target_compile_options(skein_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -ffp-contract=off $<$<BOOL:${SKEIN_WERROR}>:-Werror>)
if(SKEIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 with -fsanitize=address and optimisation reports false -Wmaybe-uninitialized inside
  # libstdc++ (<regex>'s std::function moves); the optimised build keeps the warning.
  target_compile_options(skein_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)

# --- Core: pure, deterministic, no DDS, no YAML -------------------------------------------------
add_library(skein_core
  common/src/core/swarm_spec.cc
  common/src/core/topology.cc
  common/src/core/link_model.cc
  common/src/core/delay_model.cc
  common/src/core/network_process.cc
  common/src/core/formation.cc
  common/src/core/trajectory.cc
  common/src/core/reference.cc
  common/src/core/history.cc
  common/src/core/simulator.cc
  common/src/core/summary.cc
  common/src/core/error_system.cc
  common/src/core/stability.cc
  common/src/core/delay_margin.cc
  common/src/core/mean_square.cc
  common/src/core/lyapunov.cc
  common/src/core/algorithm1.cc
  common/src/core/sample_check.cc
  common/src/core/agent_controller.cc
  common/src/core/link_relay.cc
  common/src/core/gain_gate.cc
)
target_include_directories(skein_core PUBLIC common/include)
target_link_libraries(skein_core PUBLIC Eigen3::Eigen PRIVATE skein_warnings)

# --- Config: the only place yaml-cpp appears --------------------------------------------------
add_library(skein_config common/src/config/load.cc common/src/config/yaml_reader.cc
  common/src/config/qos.cc common/src/config/netem_change.cc)
target_link_libraries(skein_config PUBLIC skein_core PRIVATE yaml-cpp skein_warnings)

# --- Wire types: generated at build time by fastddsgen (never committed) ------------------------
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(SKEIN_IDL_OUT ${CMAKE_BINARY_DIR}/idl_gen)
set(SKEIN_IDL_SOURCES ${SKEIN_IDL_OUT}/skein.cxx ${SKEIN_IDL_OUT}/skeinPubSubTypes.cxx
  ${SKEIN_IDL_OUT}/skeinTypeObject.cxx)
add_custom_command(
  OUTPUT ${SKEIN_IDL_SOURCES} ${SKEIN_IDL_OUT}/skein.h ${SKEIN_IDL_OUT}/skeinPubSubTypes.h
    ${SKEIN_IDL_OUT}/skeinTypeObject.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SKEIN_IDL_OUT}
  COMMAND ${FASTDDSGEN} -typeobject -replace -d ${SKEIN_IDL_OUT} ${CMAKE_SOURCE_DIR}/idl/skein.idl
  COMMAND ${CMAKE_COMMAND} -DFILE=${SKEIN_IDL_OUT}/skeinTypeObject.cxx
    -P ${CMAKE_SOURCE_DIR}/cmake/patch_typeobject.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/skein.idl ${CMAKE_SOURCE_DIR}/cmake/patch_typeobject.cmake
  COMMENT "fastddsgen -typeobject idl/skein.idl"
  VERBATIM)
add_library(skein_msgs STATIC ${SKEIN_IDL_SOURCES})
target_include_directories(skein_msgs SYSTEM PUBLIC ${SKEIN_IDL_OUT})
target_link_libraries(skein_msgs PUBLIC fastrtps fastcdr)
set_target_properties(skein_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- DDS wiring shared by agent, netem and ground station (the only Fast DDS includes) ---------
add_library(skein_dds common/src/dds/participant.cc common/src/dds/topics.cc common/src/dds/convert.cc
  common/src/dds/link_dst_filter.cc)
target_link_libraries(skein_dds PUBLIC skein_core skein_config skein_msgs PRIVATE skein_warnings)

# --- Tools ------------------------------------------------------------------------------------
add_library(skein_cli common/src/cli/args.cc common/src/cli/output.cc common/src/cli/run_output.cc
  common/src/cli/process.cc common/src/cli/common_options.cc)
target_link_libraries(skein_cli PUBLIC skein_core PRIVATE skein_warnings)

add_executable(skein-sim common/tools/skein_sim.cc)
target_link_libraries(skein-sim PRIVATE skein_config skein_cli skein_warnings)
add_executable(skein-analyze common/tools/skein_analyze.cc)
target_link_libraries(skein-analyze PRIVATE skein_config skein_cli skein_warnings)

# --- Tests ------------------------------------------------------------------------------------
enable_testing()
include(GoogleTest)
set(SKEIN_TEST_SOURCES
  tests/core/random_test.cc
  tests/core/topology_test.cc
  tests/core/formation_test.cc
  tests/core/history_test.cc
  tests/core/controller_test.cc
  tests/core/simulator_test.cc
  tests/core/error_system_test.cc
  tests/core/stability_test.cc
  tests/core/delay_margin_test.cc
  tests/core/mean_square_test.cc
  tests/core/paper_reproduction_test.cc
  tests/core/agent_controller_test.cc
  tests/core/sample_check_test.cc
  tests/config/load_test.cc
  tests/config/qos_test.cc
)
add_executable(skein_tests ${SKEIN_TEST_SOURCES})
target_link_libraries(skein_tests PRIVATE skein_core skein_config GTest::gtest_main skein_warnings)
target_compile_definitions(skein_tests PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config"
  SKEIN_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
gtest_discover_tests(skein_tests DISCOVERY_TIMEOUT 60)

# CLI smoke tests: the shipped scenarios run through the real binaries.
add_test(NAME cli.sim_paper_json COMMAND skein-sim --config ${CMAKE_SOURCE_DIR}/config/paper_switching_tau2.yaml --json)
add_test(NAME cli.analyze_paper_json COMMAND skein-analyze --config ${CMAKE_SOURCE_DIR}/config/paper_switching_tau2.yaml --json --lyapunov-steps 2000 --lyapunov-runs 8 --algorithm1-runs 20)
add_test(NAME cli.sim_bad_config COMMAND skein-sim --config ${CMAKE_SOURCE_DIR}/tests/data/bad_sigma.yaml)
set_tests_properties(cli.sim_bad_config PROPERTIES WILL_FAIL TRUE)

# --- Benchmarks (not part of ctest) -----------------------------------------------------------
if(SKEIN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(skein_bench tests/bench/simulator_bench.cc tests/bench/analysis_bench.cc)
  target_link_libraries(skein_bench PRIVATE skein_core skein_config benchmark::benchmark_main skein_warnings)
  target_compile_definitions(skein_bench PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
endif()

# --- Processes ---------------------------------------------------------------------------------
add_executable(skein_agent agent/main.cc agent/agent_node.cc)
target_link_libraries(skein_agent PRIVATE skein_dds skein_cli skein_warnings)
add_executable(skein_netem netem/main.cc netem/netem_node.cc)
target_link_libraries(skein_netem PRIVATE skein_dds skein_cli skein_warnings)

# --- Real-process DDS tests (label "dds"); each uses its own DDS domain ------------------------
add_executable(skein_inject tests/dds/inject.cc)
target_link_libraries(skein_inject PRIVATE skein_dds skein_cli skein_warnings)
# The DDS wiring inside one process (content filter, resource limits): plain gtests, no label.
add_executable(skein_dds_tests tests/dds/unit/dds_wiring_test.cc)
target_link_libraries(skein_dds_tests PRIVATE skein_dds GTest::gtest_main skein_warnings)
gtest_discover_tests(skein_dds_tests DISCOVERY_TIMEOUT 60)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(t lockstep_bitexact realtime bad_samples stale_and_dead config_errors)
  add_test(NAME dds.${t} COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/dds/${t}_test.py)
  set_tests_properties(dds.${t} PROPERTIES LABELS dds TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()

# --- Ground station ----------------------------------------------------------------------------
# skein_ground: publishes the mission, records the swarm into SQLite (WAL), prints the summary;
# `skein_ground export` writes skein-sim's CSVs from a recording. Headers are included from the
# source root ("ground_station/recorder.h").
find_package(SQLite3 REQUIRED)
add_library(skein_ground_lib ground_station/recorder.cc ground_station/export.cc
  ground_station/live_view.cc)
target_include_directories(skein_ground_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skein_ground_lib PUBLIC skein_dds skein_cli SQLite::SQLite3
  PRIVATE skein_warnings)
add_executable(skein_ground ground_station/main.cc)
target_link_libraries(skein_ground PRIVATE skein_ground_lib skein_warnings)

add_executable(skein_ground_tests tests/ground/recorder_test.cc tests/ground/live_view_test.cc)
target_link_libraries(skein_ground_tests PRIVATE skein_ground_lib GTest::gtest_main skein_warnings)
target_compile_definitions(skein_ground_tests PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
gtest_discover_tests(skein_ground_tests DISCOVERY_TIMEOUT 60)
add_test(NAME cli.ground_help COMMAND skein_ground --help)
add_test(NAME cli.ground_export_help COMMAND skein_ground export --help)
# --- End ground station ------------------------------------------------------------------------

# --- DDS benchmarks ---------------------------------------------------------------------------
# skein_hop_bench: one raw DDS hop vs agent -> netem -> agent (tests/bench/README.md). Not ctest.
if(SKEIN_BUILD_BENCHMARKS)
  add_executable(skein_hop_bench tests/bench/dds_hop_bench.cc)
  target_link_libraries(skein_hop_bench PRIVATE skein_dds skein_cli skein_warnings)
  target_compile_definitions(skein_hop_bench PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
endif()
