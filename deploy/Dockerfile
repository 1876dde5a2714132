# deploy/Dockerfile: the Pond render server image, two stages on one base.
#   build-deps  Debian + `install-deps.sh build` (compiler, CMake, headers)
#   build       the `pond` binary: CMake Release, tests off, stripped
#   runtime     Debian + `install-deps.sh runtime` (Mesa EGL + llvmpipe, libpng,
#               Boost), web/ and the binary; non-root; the server is PID 1
#
#   docker build -f deploy/Dockerfile -t pond .
#   podman build --isolation chroot --format docker \
#     --build-arg BASE_IMAGE=localhost/debian:bookworm-slim -f deploy/Dockerfile -t localhost/pond .
#
# GPU: with the NVIDIA container toolkit (`docker run --gpus all`) the driver's
# libEGL_nvidia.so.0 is mounted in and glvnd finds it through 10_nvidia.json;
# without one, glvnd falls through to Mesa and the server renders on llvmpipe.
# --format docker keeps HEALTHCHECK (the OCI image format has no such field).
ARG BASE_IMAGE=debian:bookworm-slim

FROM ${BASE_IMAGE} AS build-deps
COPY deploy/install-deps.sh /usr/local/sbin/pond-install-deps
RUN pond-install-deps build

FROM build-deps AS build
WORKDIR /src
COPY . .
RUN cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DPOND_BUILD_TESTS=OFF >/dev/null \
 && ninja -C build/release pond \
 && install -D -s -m 0755 build/release/cli/pond /out/pond \
 && mkdir -p /out/web && if [ -d web ]; then cp -a web/. /out/web/; fi

FROM ${BASE_IMAGE} AS runtime
COPY deploy/install-deps.sh /usr/local/sbin/pond-install-deps
RUN pond-install-deps runtime \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log \
 && groupadd --system --gid 10001 pond \
 && useradd --system --uid 10001 --gid 10001 --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin pond
COPY deploy/image/10_nvidia.json /usr/share/glvnd/egl_vendor.d/10_nvidia.json
COPY deploy/image/healthcheck.sh /usr/local/bin/pond-healthcheck
# web/ through the build stage: a checkout without web files still builds.
COPY --from=build /out/web /opt/pond/web
COPY --from=build /out/pond /usr/local/bin/pond
# Fail the build here, not at start-up, when a shared library is missing.
RUN ! ldd /usr/local/bin/pond | grep 'not found'

# The toolkit mounts the driver's EGL/GL libraries only with `graphics`.
# Mesa's shader cache goes to /tmp, the one writable path under a read-only root.
ENV NVIDIA_VISIBLE_DEVICES=all \
    NVIDIA_DRIVER_CAPABILITIES=graphics,compute,utility \
    XDG_CACHE_HOME=/tmp/.cache \
    POND_PORT=8080

USER 10001:10001
WORKDIR /tmp
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 CMD ["/usr/local/bin/pond-healthcheck"]
STOPSIGNAL SIGTERM
# Exec form: pond itself is PID 1 and gets SIGTERM; it stops cleanly by itself.
# When changing the port in CMD, set POND_PORT to match for the health check.
ENTRYPOINT ["/usr/local/bin/pond"]
CMD ["serve", "--listen", "0.0.0.0:8080", "--web", "/opt/pond/web"]
