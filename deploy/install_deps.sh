#!/usr/bin/env bash
# Installs the Debian 12 packages pivot mesh needs to build, test and run.
# Idempotent: packages already present are skipped; apt runs only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  # DDS
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libtinyxml2-dev libasio-dev
  # Cyclone DDS: the other-vendor client used by interoperability tests
  cyclonedds-dev cyclonedds-tools
  # robotics
  libeigen3-dev libbullet-dev libbullet-extras-dev libceres-dev liburdfdom-dev
  # generic libraries
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # plots, network namespaces, security certificates
  gnuplot-nox iproute2 openssl procps
  # operator console: WebSocket/HTTP server (Boost.Beast) and the browser its test drives
  libboost-dev chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node.js runs the interoperability check against MCAP readers this project did not write
# (@mcap/core). Any node >= 18 on PATH will do; otherwise take Debian's.
if ! command -v node >/dev/null 2>&1; then missing+=(nodejs); fi
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "pivot: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
