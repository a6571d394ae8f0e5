# coop-dds in two stages: a build stage with the compilers and Fast DDS's code generator builds
# the four programs only (no tests, no benchmarks); the runtime stage holds those programs, the
# scenarios and the profiles over Debian's runtime libraries, nothing else.
# DEBIAN_RELEASE picks the base and its Fast DDS: 13 (Fast DDS 3.1.2, the default) or 12 (Fast
# DDS 2.9.1); each has its package lists, docker/packages-{build,runtime}-<release>.txt.
# Build from the repository root: docker-compose -f docker/docker-compose.yml build
# (scripts/test_containers.sh builds and runs it with an engine of its own; docs/containers.md).
#
# Each stage installs its package list before it copies any source, so a source change
# rebuilds from the COPY on and reuses the apt layer.

ARG DEBIAN_RELEASE=13
FROM debian:${DEBIAN_RELEASE} AS build
ARG DEBIAN_RELEASE
ARG DEBIAN_FRONTEND=noninteractive
COPY docker/packages-build-${DEBIAN_RELEASE}.txt /tmp/packages-build.txt
RUN apt-get update -qq \
 && xargs -a /tmp/packages-build.txt apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/coop-dds
COPY CMakeLists.txt ./
COPY idl idl
COPY include include
COPY src src
# The run folder's format, which the build compiles in (src/core/CMakeLists.txt).
COPY scripts/run_folder.json scripts/run_folder.json
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCOOP_BUILD_TESTS=OFF \
          -DCOOP_BUILD_BENCHMARKS=OFF >/dev/null \
 && cmake --build build -j"$(nproc)" --target coop coop_simulator coop_agent coop_recorder

FROM debian:${DEBIAN_RELEASE}
ARG DEBIAN_RELEASE
ARG DEBIAN_FRONTEND=noninteractive
COPY docker/packages-runtime-${DEBIAN_RELEASE}.txt /tmp/packages-runtime.txt
RUN apt-get update -qq \
 && xargs -a /tmp/packages-runtime.txt apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/packages-runtime.txt
# The programs read profiles/coop.xml under the build stage's source folder by default
# (COOP_SOURCE_DIR), so the runtime keeps that folder.
WORKDIR /opt/coop-dds
COPY profiles profiles
COPY scenarios scenarios
COPY --from=build /opt/coop-dds/build/src/programs/coop /opt/coop-dds/build/src/programs/coop_simulator \
     /opt/coop-dds/build/src/programs/coop_agent /opt/coop-dds/build/src/programs/coop_recorder \
     /opt/coop-dds/bin/
ENV PATH=/opt/coop-dds/bin:$PATH
CMD ["coop", "--help"]
