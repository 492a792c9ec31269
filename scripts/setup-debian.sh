#!/usr/bin/env bash
# Installs the Debian 12 packages parasim needs to build, test, fuzz, benchmark and plot (clang-14
# and its runtime libraries, libFuzzer and the sanitizers, for tests/fuzz: docs/fuzzing.md; openssl
# for the DDS Security demo, scripts/make-security-demo.sh; slurm-wlm and munge for the one-node
# Slurm test of scripts/slurm-campaign.sh, tests/scripts/slurm_campaign_test.sh; python3-yaml to
# read the Kubernetes manifests, tests/scripts/k8s_manifest_test.py).
# Idempotent: packages already present are left alone; safe to run again.
# SUNDIALS is not among them: Debian 12's is compiled without optimisation, and
# scripts/build-sundials.sh builds the same release from Debian's source package instead (it
# needs build-essential's dpkg-dev, cmake and ninja from here).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev libcli11-dev libyaml-cpp-dev libdragonbox-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhdf5-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  openssl libssl-dev
  cyclonedds-dev cyclonedds-tools
  clang-14 libclang-rt-14-dev
  python3 python3-matplotlib python3-numpy
  libboost-dev nlohmann-json3-dev
  chromium
  slurm-wlm munge python3-yaml
)
# node and npm for the Open MCT app and its tests: Debian's, unless a node with npm is there
# already (another distribution of it would conflict with Debian's npm package).
if ! command -v npm >/dev/null; then packages+=(nodejs npm); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-debian: all ${#packages[@]} packages already installed"
else
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "setup-debian: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The Open MCT app's npm packages (docs/openmct.md), from its lockfile: Open MCT, and for the
# tests the ws package and puppeteer-core, which drives Debian's chromium (no browser download).
app_dir="$(dirname "$0")/../client_examples/openmct"
if command -v npm >/dev/null && [ ! -f "$app_dir/node_modules/.package-lock.json" ]; then
  echo "setup-debian: npm ci in client_examples/openmct"
  (cd "$app_dir" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi
