# SPDX-License-Identifier: Apache-2.0
# shoal's container image: the four executables built from this source tree
# on Debian 12, run as an unprivileged user. One image serves every service of
# a swarm (plant, supervisor, drones, and the viewer of compose.py generate
# --view); the compose file picks the command.
#
#   podman build -f deploy/containers/Dockerfile \
#       --build-arg BASE_IMAGE=shoal-debian:bookworm -t shoal:latest .
#   docker build -f deploy/containers/Dockerfile -t shoal:latest .
#
# BASE_IMAGE is any Debian 12 image: debian:bookworm from a registry, or the
# local one deploy/containers/base-image.sh makes where no registry is reachable.
ARG BASE_IMAGE=debian:bookworm

FROM ${BASE_IMAGE} AS build
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      build-essential cmake pkg-config \
      libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev \
      nlohmann-json3-dev cyclonedds-dev cyclonedds-tools libssl-dev \
      libzstd-dev zlib1g-dev libboost-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# The commit the tree was at (the build context has no .git): --version says it.
ARG SHOAL_GIT_COMMIT=unknown
COPY CMakeLists.txt ./
COPY idl idl
COPY common common
COPY plant plant
COPY agents agents
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHOAL_BUILD_TESTS=OFF \
      -DSHOAL_GIT_COMMIT="${SHOAL_GIT_COMMIT}" >/dev/null \
 && cmake --build build -j"$(nproc)" \
      --target shoal-plant shoal-drone shoal-supervisor shoal-view \
 && strip --strip-debug build/bin/shoal-plant build/bin/shoal-drone build/bin/shoal-supervisor \
      build/bin/shoal-view

FROM ${BASE_IMAGE}
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libddsc0debian libssl3 libyaml-cpp0.7 libspdlog1.10 libfmt9 libzstd1 zlib1g \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin
ARG SHOAL_UID=10001
RUN useradd --uid "${SHOAL_UID}" --user-group --no-create-home --home-dir /runs shoal \
 && install -d -o shoal -g shoal /runs
COPY --from=build /src/build/bin/shoal-plant /src/build/bin/shoal-drone \
     /src/build/bin/shoal-supervisor /src/build/bin/shoal-view /usr/local/bin/
COPY deploy/scenarios /usr/local/share/shoal/scenarios
COPY deploy/cyclonedds-network.xml /etc/shoal/cyclonedds.xml
ENV CYCLONEDDS_URI=file:///etc/shoal/cyclonedds.xml
USER shoal
WORKDIR /runs
CMD ["shoal-supervisor", "--help"]
