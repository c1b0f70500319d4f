#!/usr/bin/env bash
# Installs the Debian packages ffrig needs (idempotent; sudo only where not root) and builds
# everything into build/ (executables in build/bin/).
#   scripts/setup.sh            install what is missing, configure, build
#   FFRIG_SKIP_INSTALL=1 ...    build only
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  liblcm-dev liblcm-bin liblcm-java default-jdk-headless
  libjchart2d-java libcommons-io-java
  python3 python3-matplotlib python3-numpy python3-scipy
  iproute2 xvfb x11-apps imagemagick
  clang-14 libclang-rt-14-dev   # scripts/fuzz.sh: libFuzzer with ASan and UBSan
)

install_packages() {
  # One dpkg-query for all of them: fast enough to run before every `scripts/rig demo`.
  local installed missing=()
  # dpkg-query exits 1 when any of them is not installed at all ("no packages found matching"):
  # that is the normal case on a fresh machine, not an error, so its status is not checked here.
  installed=$( (dpkg-query -W -f='${Package} ${Status}\n' "${PACKAGES[@]}" 2>/dev/null || true) |
              awk '$NF == "installed" {print $1}')
  for p in "${PACKAGES[@]}"; do
    grep -qx -- "$p" <<<"$installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  echo "setup: installing ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

if [ "${FFRIG_SKIP_INSTALL:-0}" != 1 ]; then install_packages; fi

jobs=$(nproc 2>/dev/null || echo 2)
# Configure once; later builds re-run CMake by themselves when a CMakeLists.txt changed.
[ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$jobs"
