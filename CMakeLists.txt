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
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)

# --- Core: pure, deterministic, no DDS, no YAML -------------------------------------------------
add_library(skein_core
  common/src/core/swarm_spec.cc
  common/src/core/topology.cc
  common/src/core/topology_generator.cc
  common/src/core/link_model.cc
  common/src/core/delay_model.cc
  common/src/core/network_process.cc
  common/src/core/formation.cc
  common/src/core/trajectory.cc
  common/src/core/motion_profile.cc
  common/src/core/assignment.cc
  common/src/core/deployment_plan.cc
  common/src/core/flight_plan_check.cc
  common/src/core/reference.cc
  common/src/core/history.cc
  common/src/core/simulator.cc
  common/src/core/summary.cc
  common/src/core/error_system.cc
  common/src/core/stability.cc
  common/src/core/delay_margin.cc
  common/src/core/ring_delay_radius.cc
  common/src/core/mean_square.cc
  common/src/core/mean_square_ring.cc
  common/src/core/lyapunov.cc
  common/src/core/algorithm1.cc
  common/src/core/sample_check.cc
  common/src/core/agent_controller.cc
  common/src/core/link_relay.cc
  common/src/core/gain_gate.cc
  common/src/core/worker_pool.cc
  common/src/core/step_kernels.cc
  common/src/core/draw_kernels.cc
  common/src/core/spectral_bound.cc
)
target_include_directories(skein_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/common/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(skein_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:skein_warnings>)
add_library(skein::core ALIAS skein_core)

# --- Config: the only place yaml-cpp appears --------------------------------------------------
add_library(skein_config common/src/config/load.cc common/src/config/yaml_reader.cc
  common/src/config/qos.cc common/src/config/netem_change.cc common/src/config/host.cc)
target_link_libraries(skein_config PUBLIC skein_core PRIVATE yaml-cpp fmt::fmt
  $<BUILD_INTERFACE:skein_warnings>)
add_library(skein::config ALIAS skein_config)

# --- Process plumbing: command line (CLI11), logging (spdlog), clocks, run outputs (JSON) --------
add_library(skein_cli common/src/cli/app.cc common/src/cli/log.cc common/src/cli/clock.cc
  common/src/cli/stop.cc common/src/cli/rt_priority.cc common/src/cli/run_output.cc
  common/src/cli/latency_histogram.cc)
target_link_libraries(skein_cli PUBLIC skein_core skein_config CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json PRIVATE skein_warnings)
add_library(skein::cli ALIAS skein_cli)

# --- Wire types: generated at build time by fastddsgen (never committed) ------------------------
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(SKEIN_IDL_OUT ${CMAKE_BINARY_DIR}/idl_gen)
# No -typeobject: Fast DDS 2.9 announces its type objects in a form XTypes implementations (Cyclone
# DDS) refuse, so readers and writers of another vendor would never match (README, "Wire types").
set(SKEIN_IDL_SOURCES ${SKEIN_IDL_OUT}/skein.cxx ${SKEIN_IDL_OUT}/skeinPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${SKEIN_IDL_SOURCES} ${SKEIN_IDL_OUT}/skein.h ${SKEIN_IDL_OUT}/skeinPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SKEIN_IDL_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${SKEIN_IDL_OUT} ${CMAKE_SOURCE_DIR}/idl/skein.idl
  COMMAND ${CMAKE_COMMAND} -DFILE=${SKEIN_IDL_OUT}/skeinPubSubTypes.cxx
    -P ${CMAKE_SOURCE_DIR}/cmake/patch_pubsubtypes.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/skein.idl ${CMAKE_SOURCE_DIR}/cmake/patch_pubsubtypes.cmake
  COMMENT "fastddsgen idl/skein.idl"
  VERBATIM)
add_library(skein_msgs STATIC ${SKEIN_IDL_SOURCES})
target_include_directories(skein_msgs SYSTEM PUBLIC ${SKEIN_IDL_OUT})
target_link_libraries(skein_msgs PUBLIC fastrtps fastcdr)
set_target_properties(skein_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- DDS wiring shared by agent, netem and ground station (the only Fast DDS includes) ---------
add_library(skein_dds common/src/dds/participant.cc common/src/dds/topics.cc common/src/dds/convert.cc
  common/src/dds/link_dst_filter.cc common/src/dds/mission_wait.cc common/src/dds/state_check.cc
  common/src/dds/state_readers.cc common/src/dds/discovery_stall.cc)
target_link_libraries(skein_dds PUBLIC skein_core skein_config skein_cli skein_msgs
  PRIVATE skein_warnings)
add_library(skein::dds ALIAS skein_dds)

# --- The processes: node logic in libraries (unit-tested), mains that parse and run -------------
# skein_process(<exe> <library> <main> <library sources...>): the library holds the node, included
# from the source root ("agent/agent_core.h"); the executable is its main.
function(skein_process exe lib main)
  add_library(${lib} ${ARGN})
  target_include_directories(${lib} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${lib} PUBLIC skein_dds PRIVATE skein_warnings)
  add_executable(${exe} ${main})
  target_link_libraries(${exe} PRIVATE ${lib} skein_warnings)
endfunction()
skein_process(skein-agent skein_agent_lib agent/main.cc agent/agent_options.cc
  agent/sample_acceptance.cc agent/neighbour_table.cc agent/agent_core.cc agent/agent_node.cc
  agent/realization_gate.cc)
skein_process(skein-netem skein_netem_lib netem/main.cc netem/netem_options.cc
  netem/reconfiguration.cc netem/link_sequencer.cc netem/relay_schedule.cc netem/netem_node.cc)
find_package(SQLite3 REQUIRED)
skein_process(skein-ground skein_ground_lib ground_station/main.cc ground_station/recorder.cc
  ground_station/export.cc ground_station/live_view.cc ground_station/ground_options.cc
  ground_station/sample_validation.cc ground_station/swarm_wait.cc
  ground_station/recording_session.cc ground_station/ground_node.cc)
target_link_libraries(skein_ground_lib PUBLIC SQLite::SQLite3)

# --- Tools ------------------------------------------------------------------------------------
# skein-sim and skein-analyze: options and logic in a library (unit-tested), mains that parse and
# run. Headers are included from the source root ("common/tools/analyze_report.h").
add_library(skein_tools common/tools/sim_command.cc common/tools/analyze_report.cc)
target_include_directories(skein_tools PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(skein_tools PUBLIC skein_cli PRIVATE skein_warnings)
add_library(skein::tools ALIAS skein_tools)
add_executable(skein-sim common/tools/skein_sim.cc)
target_link_libraries(skein-sim PRIVATE skein_tools skein_warnings)
add_executable(skein-analyze common/tools/skein_analyze.cc)
target_link_libraries(skein-analyze PRIVATE skein_tools skein_warnings)
# A hostile peer for the DDS tests: publishes spoofed, non-finite, future and unknown states.
add_executable(skein-inject tests/dds/inject.cc)
target_link_libraries(skein-inject PRIVATE skein_dds skein_warnings)

# --- Unit tests (GoogleTest) ------------------------------------------------------------------
enable_testing()
include(GoogleTest)
set(SKEIN_TEST_SOURCES
  tests/core/random_test.cc
  tests/core/topology_test.cc
  tests/core/topology_generator_test.cc
  tests/core/formation_test.cc
  tests/core/history_test.cc
  tests/core/controller_test.cc
  tests/core/simulator_test.cc
  tests/core/error_system_test.cc
  tests/core/stability_test.cc
  tests/core/spectral_bound_test.cc
  tests/core/delay_margin_test.cc
  tests/core/ring_delay_radius_test.cc
  tests/core/delay_margin_ring_test.cc
  tests/core/mean_square_test.cc
  tests/core/mean_square_ring_test.cc
  tests/core/paper_reproduction_test.cc
  tests/core/agent_controller_test.cc
  tests/core/sample_check_test.cc
  tests/core/assignment_test.cc
  tests/core/motion_profile_test.cc
  tests/core/deployment_plan_test.cc
  tests/core/flight_plan_check_test.cc
  tests/config/load_test.cc
  tests/config/deployment_plan_load_test.cc
  tests/config/qos_test.cc
)
# skein_gtest(<name> LIBS <libraries...> SOURCES <files...>): a GoogleTest binary, each test a ctest.
function(skein_gtest name)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main skein_warnings)
  target_compile_definitions(${name} PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config"
    SKEIN_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
skein_gtest(skein_tests LIBS skein_core skein_config SOURCES ${SKEIN_TEST_SOURCES})
if(SKEIN_SANITIZE)
  # The asan preset compiles at -O0, which halves its build time against -O1; the numeric core and
  # the tests that compute dense references stay at -O1, because at -O0 Eigen makes skein_tests
  # about 100 times slower.
  target_compile_options(skein_core PRIVATE -O1)
  set_source_files_properties(tests/core/delay_margin_test.cc tests/core/delay_margin_ring_test.cc
    tests/core/ring_delay_radius_test.cc tests/core/mean_square_test.cc
    tests/core/mean_square_ring_test.cc tests/core/spectral_bound_test.cc
    tests/core/topology_generator_test.cc tests/core/simulator_test.cc
    PROPERTIES COMPILE_OPTIONS -O1)
endif()
skein_gtest(skein_cli_tests LIBS skein_cli SOURCES tests/cli/app_test.cc
  tests/cli/log_throttle_test.cc tests/cli/latency_histogram_test.cc)
# The DDS wiring inside one process (real participants, filters, limits, endpoints, mission).
skein_gtest(skein_dds_tests LIBS skein_dds SOURCES tests/dds/unit/dds_wiring_test.cc
  tests/dds/unit/convert_test.cc tests/dds/unit/endpoint_test.cc tests/dds/unit/mission_wait_test.cc
  tests/dds/unit/discovery_stall_test.cc)
# The secured stall test makes its own PKI with the build's copy of skein-pki.
target_compile_definitions(skein_dds_tests PRIVATE SKEIN_PKI_TOOL="${CMAKE_BINARY_DIR}/skein-pki")
skein_gtest(skein_agent_tests LIBS skein_agent_lib SOURCES tests/agent/sample_acceptance_test.cc
  tests/agent/neighbour_table_test.cc tests/agent/agent_core_test.cc
  tests/agent/agent_options_test.cc
  tests/agent/realization_gate_test.cc)
skein_gtest(skein_netem_tests LIBS skein_netem_lib SOURCES tests/netem/reconfiguration_test.cc
  tests/netem/link_sequencer_test.cc tests/netem/relay_schedule_test.cc)
skein_gtest(skein_ground_tests LIBS skein_ground_lib SOURCES tests/ground/recorder_test.cc
  tests/ground/live_view_test.cc tests/ground/sample_validation_test.cc
  tests/ground/swarm_wait_test.cc tests/ground/recording_session_test.cc)
# skein-sim's and skein-analyze's options, runs and JSON report (the keys the scripts read).
skein_gtest(skein_tools_tests LIBS skein_tools SOURCES tests/tools/analyze_report_test.cc
  tests/tools/sim_command_test.cc)
# The realtime loops' per-tick work allocates nothing (a global operator new that counts; its own
# binary, so the counting replaces no other test's allocator). Not under the sanitizers, whose
# runtime owns operator new.
if(NOT SKEIN_SANITIZE)
  skein_gtest(skein_alloc_tests LIBS skein_agent_lib skein_netem_lib SOURCES
    tests/alloc/realtime_alloc_test.cc)
endif()

# CLI smoke tests: the shipped scenarios run through the real binaries.
add_test(NAME cli.sim_paper_json COMMAND skein-sim --config ${CMAKE_SOURCE_DIR}/config/paper_switching_tau2.yaml --json)
add_test(NAME cli.analyze_paper_json COMMAND skein-analyze --config ${CMAKE_SOURCE_DIR}/config/paper_switching_tau2.yaml --json --lyapunov-steps 2000 --lyapunov-runs 8 --algorithm1-runs 20)
# The planned case 2 (sub-formations) ends on its targets: after arrival the final RMS error is the
# distance to them (measured 1.2e-8 m; the regex accepts 1e-7 and below).
add_test(NAME cli.sim_deploy_case2_groups COMMAND skein-sim --config
  ${CMAKE_SOURCE_DIR}/config/deploy_case2_groups.yaml --json)
set_tests_properties(cli.sim_deploy_case2_groups PROPERTIES
  PASS_REGULAR_EXPRESSION "\"final_rms_error_m\":[0-9.]+e-(0[7-9]|[1-9][0-9])")
add_test(NAME cli.sim_bad_config COMMAND skein-sim --config ${CMAKE_SOURCE_DIR}/tests/data/bad_sigma.yaml)
set_tests_properties(cli.sim_bad_config PROPERTIES WILL_FAIL TRUE)
foreach(bin skein-agent skein-netem skein-ground skein-sim skein-analyze skein-inject skein-crtp)
  add_test(NAME cli.help.${bin} COMMAND ${bin} --help)
endforeach()
add_test(NAME cli.help.skein-ground-export COMMAND skein-ground export --help)
add_test(NAME cli.help.skein-netem-set COMMAND skein-netem set --help)

# --- Real-process tests (pytest, run by ctest; label "dds"); each uses its own DDS domain --------
# Debian's interpreter: it has python3-yaml, -psutil and -pytest (the python3 first on PATH may not).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import yaml, psutil, pytest"
  RESULT_VARIABLE SKEIN_PY_MODULES_MISSING OUTPUT_QUIET ERROR_QUIET)
if(SKEIN_PY_MODULES_MISSING)
  message(FATAL_ERROR "${Python3_EXECUTABLE} lacks python3-yaml, python3-psutil or python3-pytest "
    "(bash .ci/setup-deps installs them; or pass -DPython3_EXECUTABLE=/usr/bin/python3)")
endif()
add_test(NAME launcher.unit COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
  ${CMAKE_SOURCE_DIR}/tests/launcher)
# skein_dds_test(<name> [TIMEOUT s] [LABELS extra...]): tests/dds/test_<name>.py as ctest dds.<name>,
# label dds (and the extra ones), run serially against this build's binaries.
function(skein_dds_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  list(PREPEND T_LABELS dds)
  add_test(NAME dds.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_SOURCE_DIR}/tests/dds/test_${name}.py)
  set_tests_properties(dds.${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    RUN_SERIAL TRUE ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
endfunction()
foreach(t lockstep_bitexact realtime bad_samples stale_and_dead config_errors uplink)
  skein_dds_test(${t})
endforeach()
# Real-time Crazyflie flights (about 4 minutes of wall time, however fast the build): the C++ they
# run is covered under the sanitizers by skein_uplink_tests, so the asan preset leaves them out.
set_tests_properties(dds.uplink PROPERTIES LABELS "dds;flight")

# --- Crazyflie uplink: CRTP codec (pure), links (radio/udp/sim), the simulated Crazyflie, and the
# ground station's uplink. One fragment per area, so each stays readable.
include(cmake/crtp.cmake)
include(cmake/crtp_link.cmake)
include(cmake/cfsim.cmake)
include(cmake/uplink.cmake)

# --- Hardening: DDS Security, the netem control plane, faults, input limits, fuzzing, soak -------
include(cmake/security.cmake)
include(cmake/control_plane.cmake)
include(cmake/faults.cmake)
include(cmake/limits.cmake)
include(cmake/fuzz.cmake)
include(cmake/soak.cmake)
include(cmake/interop.cmake)

# --- Topology generators across implementations ------------------------------------------------
# The edges the scenario loader generates (skein-print-edges) must equal, in order, those of the
# separate Python implementation in bench/peer_numpy.py --print-edges (Debian's python3: numpy,
# yaml). tests/config/compare_edges.sh runs both and diffs them.
add_executable(skein-print-edges tests/config/print_edges.cc)
target_link_libraries(skein-print-edges PRIVATE skein_config skein_warnings)
set(SKEIN_TOPOLOGY_DIR ${CMAKE_BINARY_DIR}/topology_scenarios)
# topology.peer_numpy_NAME: SCENARIO through the loader vs. the peer with the options after it.
function(skein_topology_peer_test name scenario)
  add_test(NAME topology.peer_numpy_${name}
    COMMAND ${CMAKE_SOURCE_DIR}/tests/config/compare_edges.sh $<TARGET_FILE:skein-print-edges>
      ${scenario} -- ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/bench/peer_numpy.py --print-edges
      ${ARGN})
endfunction()
# A generated scenario file of N agents with `topology: TOPOLOGY`.
function(skein_topology_scenario name num_agents topology)
  file(CONFIGURE OUTPUT ${SKEIN_TOPOLOGY_DIR}/${name}.yaml
    CONTENT "num_agents: ${num_agents}\nsigma: 0.2\ntopology: ${topology}\n")
endfunction()
# The benchmarks' graph: degree 6, default seed, against the peer's own `--graph regular6`.
foreach(n 4 8 10 64 256 1000 4096)
  skein_topology_scenario(regular6_n${n} ${n} "{kind: random_regular, degree: 6}")
  skein_topology_peer_test(regular6_n${n} ${SKEIN_TOPOLOGY_DIR}/regular6_n${n}.yaml
    --n ${n} --graph regular6)
endforeach()
# Every kind through both scenario readers (NAME, N, topology).
set(SKEIN_TOPOLOGY_CASES
  "random_regular_d1|30|{kind: random_regular, degree: 1, seed: 0}"
  "random_regular_d3|100|{kind: random_regular, degree: 3, seed: 12345}"
  "random_regular_d16|500|{kind: random_regular, degree: 16, seed: 18446744073709551615}"
  "ring_n2|2|{kind: ring}"
  "ring_n7|7|{kind: ring}"
  "complete_n9|9|{kind: complete}"
  "grid_3x5|15|{kind: grid, rows: 3, cols: 5}"
  "grid_1x5_wrap|5|{kind: grid, rows: 1, cols: 5, wrap: true}"
  "grid_2x6_wrap|12|{kind: grid, rows: 2, cols: 6, wrap: true}"
  "grid_6x4_wrap|24|{kind: grid, rows: 6, cols: 4, wrap: true}")
foreach(case IN LISTS SKEIN_TOPOLOGY_CASES)
  string(REPLACE "|" ";" fields "${case}")
  list(GET fields 0 name)
  list(GET fields 1 num_agents)
  list(GET fields 2 topology)
  skein_topology_scenario(${name} ${num_agents} "${topology}")
  skein_topology_peer_test(${name} ${SKEIN_TOPOLOGY_DIR}/${name}.yaml
    --config ${SKEIN_TOPOLOGY_DIR}/${name}.yaml)
endforeach()
# The shipped scale scenarios, and one that lists its edges.
foreach(name scale_ring_4096 scale_random_regular_256 paper_deployment_case2)
  skein_topology_peer_test(${name} ${CMAKE_SOURCE_DIR}/config/${name}.yaml
    --config ${CMAKE_SOURCE_DIR}/config/${name}.yaml)
endforeach()

# --- Benchmarks (not part of ctest) -----------------------------------------------------------
if(SKEIN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(skein-bench tests/bench/simulator_bench.cc tests/bench/analysis_bench.cc
    tests/bench/startup_bench.cc)
  target_link_libraries(skein-bench PRIVATE skein_core skein_config benchmark::benchmark_main
    skein_warnings)
  target_compile_definitions(skein-bench PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
  # One raw DDS hop vs agent -> netem -> agent (tests/bench/README.md).
  add_executable(skein-hop-bench tests/bench/dds_hop_bench.cc)
  target_link_libraries(skein-hop-bench PRIVATE skein_dds skein_warnings)
  target_compile_definitions(skein-hop-bench PRIVATE SKEIN_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
endif()

# --- Install and the exported CMake package: find_package(skein) gives skein::core, skein::config -
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(skein_core PROPERTIES EXPORT_NAME core)
set_target_properties(skein_config PROPERTIES EXPORT_NAME config)
install(TARGETS skein_core skein_config EXPORT skeinTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY common/include/skein/core common/include/skein/config
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skein)
install(TARGETS skein-agent skein-netem skein-ground skein-sim skein-analyze skein-crtp skein-cfsim
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT skeinTargets NAMESPACE skein:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skein)
configure_package_config_file(cmake/skeinConfig.cmake.in ${CMAKE_BINARY_DIR}/skeinConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skein)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/skeinConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/skeinConfig.cmake ${CMAKE_BINARY_DIR}/skeinConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skein)
# A consumer project builds against the installed package and runs (tests/package/); not for the
# sanitizer build, whose static libraries need the sanitizer runtime in the consumer too.
if(NOT SKEIN_SANITIZE)
  add_test(NAME package.find_package COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_BINARY_DIR}/package_test -P ${CMAKE_SOURCE_DIR}/tests/package/run.cmake)
endif()
include(cmake/packaging.cmake)
include(cmake/docker.cmake)
include(cmake/netns.cmake)
include(cmake/test_tiers.cmake)
