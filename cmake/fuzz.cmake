# libFuzzer targets (tests/fuzz/README.md): the scenario, QoS and netem-change loaders, the sample
# check, every wire type's deserialisation plus its conversion, and the CRTP decoders.
#
# SKEIN_FUZZ=ON (clang only; the "fuzz" preset) builds the whole build dir with
# -fsanitize=fuzzer-no-link,address,undefined, so the libraries the targets call carry coverage and
# the sanitizers, and links the fuzz executables with -fsanitize=fuzzer. ctest -L fuzz runs each
# target for SKEIN_FUZZ_SECONDS on its seed corpus (tests/fuzz/corpus/<target>) and fails on a
# crash, a leak, an out-of-memory or a timeout.
option(SKEIN_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz/README.md)" OFF)
set(SKEIN_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs under ctest -L fuzz")

if(SKEIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKEIN_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
      "configure a fresh build dir with -DCMAKE_CXX_COMPILER=clang++ or `cmake --preset fuzz`")
  endif()
  # CMAKE_CXX_FLAGS is read at the end of the directory, so this reaches every target, including
  # those defined before this file was included. -fno-sanitize-recover: UBSan findings abort, so
  # libFuzzer records them as crashes.
  set(SKEIN_FUZZ_SANITIZERS "-fsanitize=address,undefined -fno-sanitize-recover=all")
  # -include fastcdr/Cdr.h: in C++20, clang finds `uint8_t == Cdr::Endianness` in Cdr.h ambiguous
  # with Fast DDS's operator==(T, const ReturnCode_t&) (fastrtps/types/TypesBase.h, reversed
  # candidate) when TypesBase.h comes first, as in the generated skein.cxx; parsing Cdr.h before
  # anything else binds it to the built-in operator, as GCC does.
  string(APPEND CMAKE_CXX_FLAGS " -fsanitize=fuzzer-no-link ${SKEIN_FUZZ_SANITIZERS}"
    " -fno-omit-frame-pointer -include fastcdr/Cdr.h")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " ${SKEIN_FUZZ_SANITIZERS}")
  string(APPEND CMAKE_SHARED_LINKER_FLAGS " ${SKEIN_FUZZ_SANITIZERS}")

  set(SKEIN_FUZZ_DIR ${CMAKE_BINARY_DIR}/fuzz)
  add_custom_target(skein_fuzz)  # builds every fuzz target: cmake --build --preset fuzz
  # skein_fuzz_target(<name> LIBS <libraries...>): tests/fuzz/<name>.cc as fuzz-<name>, and the
  # ctest fuzz.<name> (label fuzz) that runs it through tests/fuzz/run.sh.
  function(skein_fuzz_target name)
    cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
    add_executable(fuzz-${name} ${CMAKE_SOURCE_DIR}/tests/fuzz/${name}.cc)
    target_include_directories(fuzz-${name} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(fuzz-${name} PRIVATE ${F_LIBS} skein_warnings)
    target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(skein_fuzz fuzz-${name})
    add_test(NAME fuzz.${name} COMMAND ${CMAKE_SOURCE_DIR}/tests/fuzz/run.sh ${name}
      ${SKEIN_FUZZ_SECONDS})
    math(EXPR timeout "${SKEIN_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout}
      ENVIRONMENT "SKEIN_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endfunction()

  skein_fuzz_target(scenario LIBS skein_config)
  skein_fuzz_target(qos LIBS skein_config)
  skein_fuzz_target(netem_change LIBS skein_config)
  skein_fuzz_target(sample_check LIBS skein_dds)
  skein_fuzz_target(wire LIBS skein_dds yaml-cpp)
  skein_fuzz_target(crtp LIBS skein_crtp skein_crtp_tool)

  # Writes the wire seeds (one serialised sample per type) into tests/fuzz/corpus/wire; run once
  # when idl/skein.idl changes (tests/fuzz/README.md). Not a fuzz target.
  add_executable(fuzz-make-wire-seeds ${CMAKE_SOURCE_DIR}/tests/fuzz/make_wire_seeds.cc)
  target_link_libraries(fuzz-make-wire-seeds PRIVATE skein_dds skein_warnings)
endif()
