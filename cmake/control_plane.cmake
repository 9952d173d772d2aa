# The netem control plane and netem's faults (config/README.md, "Runtime changes to netem"):
# changes on skein/netem_change admitted only from skein_ground / skein_netem_ctl and validated as
# a change file is, answered on skein/netem_config; a lockstep abort on a silent agent; realtime
# dead / back agents; netem restarted mid-mission.
target_sources(skein_netem_lib PRIVATE netem/control_plane.cc)
target_sources(skein_netem_tests PRIVATE tests/netem/control_plane_test.cc
  tests/netem/netem_change_test.cc)

foreach(t control_plane netem_faults)
  add_test(NAME dds.${t} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_SOURCE_DIR}/tests/dds/test_${t}.py)
  set_tests_properties(dds.${t} PROPERTIES LABELS dds TIMEOUT 900 RUN_SERIAL TRUE
    ENVIRONMENT "SKEIN_BUILD_DIR=${CMAKE_BINARY_DIR}")
endforeach()

# A raw NetemChange from any participant name, unvalidated: what a hostile participant can send.
add_executable(skein-change-poke tests/netem/change_poke.cc)
target_link_libraries(skein-change-poke PRIVATE skein_dds skein_warnings)
