# parasim: multi-stage image. Build stage on Debian 12 with the project's own set-up script;
# slim runtime stage with the server, the clients, the offline tool and the configuration.
#   docker build -f docker/Dockerfile -t parasim .        (context: the repository root)
#   docker run --rm --network host --ipc host parasim      (the server; see docker/README.md)

FROM debian:bookworm-slim AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY scripts/setup-debian.sh scripts/setup-debian.sh
RUN scripts/setup-debian.sh && rm -rf /var/lib/apt/lists/*
# SUNDIALS with optimisation from Debian's source package, in its own layer (static libraries,
# linked into the executables: the runtime stage needs no SUNDIALS package).
COPY scripts/build-sundials.sh scripts/build-sundials.sh
RUN scripts/build-sundials.sh
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPARASIM_BUILD_TESTS=OFF \
          -DPARASIM_BUILD_BENCH=OFF -DPARASIM_SUNDIALS=bundled -DCMAKE_INSTALL_PREFIX=/opt/parasim \
 && cmake --build /build -j "$(nproc)" \
 && cmake --install /build

FROM debian:bookworm-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# The shared libraries the executables link (found with ldd), and Fast DDS' tools for
# `fastdds shm clean`; python3-matplotlib for `parasim run --plot`.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      libfastrtps2.9 libfastcdr1 libfoonathan-memory0.7.2 libtinyxml2-9 libssl3 libsqlite3-0 \
      libyaml-cpp0.7 libspdlog1.10 libfmt9 \
      python3-minimal python3-matplotlib \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/parasim /opt/parasim
ENV PATH=/opt/parasim/bin:$PATH \
    PARASIM_QOS_FILE=/opt/parasim/share/parasim/config/qos/parasim_qos.xml
RUN useradd --create-home --uid 1000 parasim && mkdir -p /data && chown parasim /data
USER parasim
WORKDIR /home/parasim
VOLUME /data
ENTRYPOINT ["parasim-server", "--config", "/opt/parasim/share/parasim/config/server.yaml", \
            "--data-dir", "/data"]
