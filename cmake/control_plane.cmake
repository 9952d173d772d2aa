# The netem control plane and netem's faults (config/README.md, "Runtime changes to netem"):
# changes on skein/netem_change admitted only from skein_ground / skein_netem_ctl and validated as
# a change file is, answered on skein/netem_config; a lockstep abort on a silent agent; realtime
# dead / back agents; netem restarted mid-mission.
target_sources(skein_netem_lib PRIVATE netem/control_plane.cc)
target_sources(skein_netem_tests PRIVATE tests/netem/control_plane_test.cc
  tests/netem/netem_change_test.cc)

skein_dds_test(control_plane TIMEOUT 900)
skein_dds_test(netem_faults TIMEOUT 900 LABELS long)  # label long: cmake/faults.cmake

# A raw NetemChange from any participant name, unvalidated: what a hostile participant can send.
add_executable(skein-change-poke tests/netem/change_poke.cc)
target_link_libraries(skein-change-poke PRIVATE skein_dds skein_warnings)
