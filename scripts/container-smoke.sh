#!/usr/bin/env bash
# Builds docker/Dockerfile and smoke-tests the image on a Debian 12 host without a Docker engine
# (podman with runc, a local Debian base image from debootstrap). Run as root.
#   scripts/container-smoke.sh            (state under $W, default /tmp/parasim-container)
set -euo pipefail
cd "$(dirname "$0")/.."
W=${W:-/tmp/parasim-container}
IMAGE=localhost/parasim:smoke
MIRROR=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || echo http://deb.debian.org/debian)
mkdir -p "$W/cfg"
step() { local s; s=$(date +%s); "$@"; echo "[time] $(( $(date +%s) - s )) s: $*" >&2; }

# 1. Tools. runc rather than Debian's default crun, which refuses some hosts' mixed cgroup layout.
if ! command -v podman >/dev/null || ! command -v runc >/dev/null || ! command -v debootstrap >/dev/null; then
  step apt-get update -q
  DEBIAN_FRONTEND=noninteractive step apt-get install -y -q --no-install-recommends podman runc debootstrap >/dev/null
fi

# 2. Private podman configuration: storage under $W, runc, rlimits within the host's hard limits.
cat > "$W/cfg/storage.conf" <<CONF
[storage]
driver = "overlay"
graphroot = "$W/storage"
runroot = "$W/run"
CONF
cat > "$W/cfg/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=$(ulimit -Hn):$(ulimit -Hn)", "nproc=4096:4096"]
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
CONF
export CONTAINERS_STORAGE_CONF=$W/cfg/storage.conf CONTAINERS_CONF=$W/cfg/containers.conf

# 3. The base image, made locally from the Debian mirror and tagged with the official name.
if ! podman image exists docker.io/library/debian:bookworm-slim; then
  [ -x "$W/rootfs/bin/sh" ] || step debootstrap --variant=minbase bookworm "$W/rootfs" "$MIRROR" >"$W/debootstrap.log"
  cat > "$W/rootfs/etc/apt/sources.list.d/debian.sources" <<SRC
Types: deb
URIs: $MIRROR
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: ${MIRROR}-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  rm -f "$W/rootfs/etc/apt/sources.list" "$W"/rootfs/var/cache/apt/archives/*.deb
  rm -rf "$W"/rootfs/var/lib/apt/lists/*
  tar -C "$W/rootfs" -c . | step podman import --change 'CMD ["bash"]' - docker.io/library/debian:bookworm-slim
fi

# 4. Build (never pull).
step podman build --pull=never --network host -f docker/Dockerfile -t "$IMAGE" .
podman image ls "$IMAGE"

# 5. Smoke tests: the offline tool on the reference mission, then the server on the host network
# answering a client in a second container.
step podman run --rm --network host --entrypoint parasim "$IMAGE" \
  run /opt/parasim/share/parasim/config/missions/ard.yaml --until-altitude 12000 -q --out /tmp/a.csv
domain=$(( ($$ % 100) + 100 ))
podman run -d --name parasim-smoke --network host --ipc host "$IMAGE" --domain "$domain" --loopback >/dev/null
trap 'podman rm -f parasim-smoke >/dev/null 2>&1 || true' EXIT
sleep 3
if podman run --rm --network host --ipc host --entrypoint parasim-ctl "$IMAGE" \
     --domain "$domain" --loopback list; then
  echo "client in a container reached the server in a container"
else
  echo "parasim-ctl list failed" >&2; podman logs parasim-smoke >&2; exit 1
fi
podman stop -t 10 parasim-smoke >/dev/null
podman logs parasim-smoke 2>&1 | tail -3
echo CONTAINER-SMOKE-OK
