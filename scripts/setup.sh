#!/usr/bin/env bash
# Installs the Debian packages ffrig needs (idempotent; sudo only where not root) and builds
# everything into build/ (executables in build/bin/). Each step says what it does and how far it
# is; the full logs are build/setup-packages.log, build/configure.log and build/build.log.
#   scripts/setup.sh            install what is missing, configure, build
#   FFRIG_SKIP_INSTALL=1 ...    build only
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git dpkg-dev file
  libeigen3-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libsodium-dev libboost-dev
  liblcm-dev liblcm-bin liblcm-java default-jdk-headless
  libmatio-dev libcsv-dev   # ffrig-import: MATLAB .mat (v7.3 through HDF5) and CSV recordings
  libzstd-dev zlib1g-dev   # ffrig-export --mcap: zstd chunks, CRC-32 (its test: npm, tests/mcap)
  libplplot-dev plplot-driver-cairo libpng-dev   # ffrig-study's Fig. 4-6 (memcairo device, PNG)
  libjchart2d-java libcommons-io-java
  mkdocs mkdocs-material   # the documentation site (mkdocs.yml, docs/), built by scripts/test.sh
  python3 python3-matplotlib python3-numpy python3-scipy python3-h5py
  python3-distributed   # ffrig-sweep: grids of the study on Dask (python/ffrig_sweep/)
  python3-jsonschema   # the launcher checks index.json, controller.json, session.json (schemas/)
  pybind11-dev python3-dev python3-pytest   # the Python module ffrig (python/) and its tests
  iproute2 nftables xvfb x11-apps imagemagick
  clang-14 libclang-rt-14-dev   # scripts/fuzz.sh: libFuzzer with ASan and UBSan
  clang-format flake8   # scripts/lint.sh (run by scripts/test.sh): C++ format, Python lint
  libcpp-httplib-dev   # ffrig-view: its HTTP server (its page's uPlot comes from npm, below)
  chromium chromium-driver python3-selenium   # ffrig-view's browser test (headless)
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
  mkdir -p build
  local log=build/setup-packages.log
  echo "setup: installing ${#missing[@]} Debian packages with apt-get (full log $log): ${missing[*]}"
  local rc=0
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q >"$log" 2>&1 || rc=$?
  if [ $rc -ne 0 ]; then
    tail -n 20 "$log" >&2
    echo "setup: 'apt-get update' failed (exit $rc): the package lists could not be fetched" >&2
    exit 1
  fi
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    "${missing[@]}" 2>&1 | package_progress "$log" || rc=$?
  if [ $rc -ne 0 ]; then
    tail -n 20 "$log" >&2
    echo "setup: 'apt-get install' failed (exit $rc) for: ${missing[*]}" >&2
    exit 1
  fi
}

# apt-get's output, whole into the log ($1, appended), and on the console a line per tenth of the
# packages set up: apt says how many it installs with their dependencies ("N newly installed"),
# and dpkg prints "Setting up P" for each.
package_progress() {
  local line total=0 done=0 shown=-1 start=$SECONDS
  while IFS= read -r line; do
    printf '%s\n' "$line" >>"$1"
    if [[ $line =~ ^[0-9]+\ upgraded,\ ([0-9]+)\ newly\ installed ]]; then
      total=${BASH_REMATCH[1]}
      echo "setup: packages: downloading and unpacking $total (with their dependencies)"
    elif [[ $line =~ ^Setting\ up\ ([^ ]+) ]]; then
      done=$((done + 1))
      local tenth=$((total > 0 ? done * 10 / total : 0))
      if [ "$tenth" -gt "$shown" ]; then
        shown=$tenth
        echo "setup: packages: $done of $total set up ($((SECONDS - start)) s; ${BASH_REMATCH[1]})"
      fi
    fi
  done
}

# The build's output, whole into the log ($1), and on the console a line when it starts and one
# per tenth of the way (CMake's Makefiles print "[ 42%] Building ...", Ninja "[12/345] ..."),
# nothing when everything was up to date.
build_progress() {
  local line pct shown=-1 start=$SECONDS
  : >"$1"
  while IFS= read -r line; do
    printf '%s\n' "$line" >>"$1"
    pct=
    if [[ $line =~ ^\[\ *([0-9]+)%\]\ (Building|Linking) ]]; then
      pct=${BASH_REMATCH[1]}
    elif [[ $line =~ ^\[([0-9]+)/([0-9]+)\]\  ]]; then
      pct=$((BASH_REMATCH[1] * 100 / BASH_REMATCH[2]))
    fi
    [ -z "$pct" ] && continue
    if [ "$shown" -lt 0 ]; then
      echo "setup: building with $jobs jobs (cmake --build build; full log $1)"
    fi
    if [ $((pct / 10)) -gt "$shown" ]; then
      shown=$((pct / 10))
      echo "setup: build $(printf '%3d' "$pct")% ($((SECONDS - start)) s)"
    fi
  done
  [ "$shown" -ge 0 ] && echo "setup: built in $((SECONDS - start)) s"
  return 0
}

# The npm packages, exactly as their lock files pin them (npm ci), into the folder beside each
# lock: view/web (uPlot for ffrig-view's page; the build copies it next to the page) and
# tests/mcap (the independent MCAP reader of ffrig-export --mcap's test). Nothing is fetched at
# run time. Node.js and npm are the machine's own (Debian 12's nodejs has no npm).
install_npm_packages() {
  local dir
  for dir in view/web tests/mcap; do
    [ -f "$dir/package-lock.json" ] || continue
    local installed="$dir/node_modules/.package-lock.json"  # npm ci writes it last
    [ -f "$installed" ] && [ "$installed" -nt "$dir/package-lock.json" ] && continue
    if ! command -v npm >/dev/null 2>&1; then
      echo "setup: npm (with Node.js) is needed for $dir's packages and is not on PATH" >&2
      exit 1
    fi
    echo "setup: npm ci in $dir (pinned by its package-lock.json; log build/npm.log)"
    mkdir -p build
    if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) >build/npm.log 2>&1; then
      cat build/npm.log >&2
      echo "setup: 'npm ci' failed in $dir; its output is above" >&2
      exit 1
    fi
  done
}

if [ "${FFRIG_SKIP_INSTALL:-0}" != 1 ]; then install_packages; fi
install_npm_packages

jobs=$(nproc 2>/dev/null || echo 2)
# Configure once; later builds re-run CMake by themselves when a CMakeLists.txt changed.
# FFRIG_CMAKE_ARGS: more configure arguments (scripts/test.sh: -DFFRIG_WERROR=ON); when given,
# they are applied to an existing build/ as well.
read -r -a extra_args <<<"${FFRIG_CMAKE_ARGS:-}"
if [ ! -f build/CMakeCache.txt ] || [ ${#extra_args[@]} -gt 0 ]; then
  rc=0
  mkdir -p build
  echo "setup: configuring the build (cmake -S . -B build; log build/configure.log)"
  cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo "${extra_args[@]}" >build/configure.log 2>&1 || rc=$?
  if [ $rc -ne 0 ]; then
    cat build/configure.log >&2
    rm -rf build/CMakeCache.txt
    echo "setup: configuring the build (cmake -S . -B build) failed (exit $rc); its output is above" >&2
    exit 1
  fi
fi
rc=0
mkdir -p build
cmake --build build -j"$jobs" 2>&1 | build_progress build/build.log || rc=$?
if [ $rc -ne 0 ]; then
  # The compiler's messages: the log's error lines and what follows them, else its end.
  grep -A4 -E 'error|Error [0-9]' build/build.log | head -n 60 >&2 || tail -n 40 build/build.log >&2
  echo "setup: the build (cmake --build build) failed (exit $rc); the compiler's messages are above (full log build/build.log)" >&2
  exit 1
fi

# The Python module (python/) in the build tree goes on the user's path: a .pth file in the
# Debian interpreter's user site, so that `python3 -c "import ffrig"` works after set-up (the
# python3-ffrig package installs it system-wide instead; FFRIG_NO_PTH=1 leaves the site alone).
module_dir="$PWD/build/lib/python3/dist-packages"
if [ "${FFRIG_NO_PTH:-0}" != 1 ] && [ -d "$module_dir" ] && [ -x /usr/bin/python3 ]; then
  if site=$(/usr/bin/python3 -m site --user-site 2>/dev/null) && mkdir -p "$site" &&
    echo "$module_dir" >"$site/ffrig-build-tree.pth"; then
    :
  else
    echo "setup: could not put the Python module on the path (no user site); use" \
      "PYTHONPATH=$module_dir" >&2
  fi
fi
