# Containers (docker/): the committed docker/docker-compose.yml must be exactly what
# docker/compose-swarm.py generates, and the compose swarm must fly on a private docker daemon.
add_test(NAME docker.compose_file COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docker/compose-swarm.py
  --check ${CMAKE_SOURCE_DIR}/docker/docker-compose.yml)
set_tests_properties(docker.compose_file PROPERTIES LABELS docker TIMEOUT 60)
# Needs root, docker.io, docker-compose and debootstrap. The daemon's data root stays in
# docker-state/ of the build dir: the first run debootstraps the base image (about 2 minutes), later
# runs reuse it and the layer cache. The image is docker/Dockerfile's runtime stage with this build
# dir's binaries (docker/Dockerfile.prebuilt; the sanitizer builds' binaries need their runtime),
# which keeps a cold run at 1.5-4 minutes on 2 cores; compiling in docker instead takes 12.5 (option
# below). The script's own time bounds fire before TIMEOUT, so it always stops its daemon.
if(NOT SKEIN_SANITIZE AND NOT SKEIN_FUZZ)
  add_test(NAME docker.compose_swarm COMMAND ${CMAKE_SOURCE_DIR}/tests/docker/compose_swarm.sh
    --binaries ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/docker-state)
  set_tests_properties(docker.compose_swarm PROPERTIES LABELS docker TIMEOUT 1200 RUN_SERIAL TRUE)
endif()
# The same swarm on the image docker/Dockerfile builds from source (the build stage included).
option(SKEIN_DOCKER_SOURCE_TEST "Add docker.compose_swarm_from_source (compiles skein in docker)" OFF)
if(SKEIN_DOCKER_SOURCE_TEST)
  add_test(NAME docker.compose_swarm_from_source COMMAND ${CMAKE_SOURCE_DIR}/tests/docker/compose_swarm.sh
    --from-source ${CMAKE_BINARY_DIR}/docker-state)
  set_tests_properties(docker.compose_swarm_from_source PROPERTIES LABELS docker TIMEOUT 3600 RUN_SERIAL TRUE)
endif()
