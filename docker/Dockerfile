# skein in a container: a build stage compiles the shipped binaries on Debian 12, a slim runtime
# stage holds only their runtime libraries, the binaries, skein-pki and config/.
#   docker build --network host -f docker/Dockerfile -t skein:latest .
# BASE: a Debian 12 image; docker/base-image.sh makes skein/bookworm-base from the Debian archive
# (no registry); with a registry: --build-arg BASE=debian:bookworm.
ARG BASE=skein/bookworm-base

# --- runtime-base: the runtime without skein's binaries (also the base of Dockerfile.prebuilt) ---
# First, so `--target runtime-base` builds nothing else (the classic builder runs every stage
# before the target).
FROM ${BASE} AS runtime-base
ARG DEBIAN_FRONTEND=noninteractive
# The security archive, whatever BASE's sources are (debian:bookworm has it, a bare one may not).
RUN grep -rqs bookworm-security /etc/apt/sources.list /etc/apt/sources.list.d/ || \
      echo "deb http://deb.debian.org/debian-security bookworm-security main" >>/etc/apt/sources.list
# The shared libraries the binaries link (ldd), openssl for skein-pki; security updates applied.
RUN apt-get update && apt-get -y upgrade && apt-get install -y --no-install-recommends \
      libfastrtps2.9 libyaml-cpp0.7 libsqlite3-0 libspdlog1.10 libfmt9 libusb-1.0-0 openssl && \
    rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin
# Not root: the PKI and the recordings live in these directories, which named volumes inherit.
RUN useradd --system --uid 900 --home-dir /var/lib/skein --create-home skein && \
    mkdir -p /var/lib/skein/pki /var/lib/skein/recordings && \
    chown -R skein:skein /var/lib/skein && chmod 700 /var/lib/skein/pki
COPY config/ /opt/skein/config/
# UDP: shared memory does not cross containers (qos_udp.yaml); the PKI where skein-pki makes it.
ENV SKEIN_QOS=/opt/skein/config/qos_udp.yaml SKEIN_PKI_DIR=/var/lib/skein/pki
USER skein
WORKDIR /var/lib/skein/recordings
CMD ["skein-agent", "--help"]

# --- build ---------------------------------------------------------------------------------------
FROM ${BASE} AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN grep -rqs bookworm-security /etc/apt/sources.list /etc/apt/sources.list.d/ || \
      echo "deb http://deb.debian.org/debian-security bookworm-security main" >>/etc/apt/sources.list
# What configure needs (top-level CMakeLists.txt: find_package/pkg_check_modules, fastddsgen, and a
# python3 with yaml, psutil and pytest); benchmarks are off, so no libbenchmark-dev.
RUN apt-get update && apt-get install -y --no-install-recommends \
      cmake ninja-build g++ pkg-config libeigen3-dev libyaml-cpp-dev libgtest-dev libcli11-dev \
      nlohmann-json3-dev libspdlog-dev libfastrtps-dev fastddsgen libsqlite3-dev \
      libusb-1.0-0-dev python3 python3-yaml python3-psutil python3-pytest && \
    rm -rf /var/lib/apt/lists/*
COPY . /src
# Only the installed executables (install(TARGETS ...) in CMakeLists.txt) and skein-pki (a script
# configured into the build dir with its governance), stripped.
ARG SKEIN_TARGETS="skein-agent skein-netem skein-ground skein-sim skein-analyze skein-crtp skein-cfsim"
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKEIN_BUILD_BENCHMARKS=OFF \
      -DSKEIN_WERROR=OFF >/dev/null && \
    cmake --build /build --target ${SKEIN_TARGETS} -- -j"$(nproc)" && \
    mkdir -p /out/bin && \
    for t in ${SKEIN_TARGETS}; do cp /build/$t /out/bin/ && strip --strip-unneeded /out/bin/$t; done && \
    cp /build/skein-pki /build/skein-pki-governance.xml /out/bin/

# --- runtime (the default target) ----------------------------------------------------------------
FROM runtime-base AS runtime
COPY --from=build /out/bin/ /usr/local/bin/
