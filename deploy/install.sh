#!/usr/bin/env bash
# Installs the Debian 12 packages ptsurg builds and runs with. Idempotent: a
# second run installs nothing and exits 0. Needs root (or sudo) for apt-get.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev catch2 libyaml-cpp-dev libcli11-dev
  libbenchmark-dev gnuplot-nox libsqlite3-dev
  libfastrtps-dev fastddsgen
  libssl-dev openssl
  libcpp-httplib-dev nlohmann-json3-dev libjs-dygraphs        # ptsurg console (docs/console.md)
  chromium chromium-driver python3-selenium                   # its browser test (tests/console)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install.sh: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
