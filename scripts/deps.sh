#!/usr/bin/env bash
# Installs the Debian packages herd needs, only those missing. Sourced by scripts/demo and scripts/test.
set -euo pipefail
HERD_DEBS=(build-essential cmake pkg-config libeigen3-dev libompl-dev libfcl-dev liboctomap-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libboost-program-options-dev
  libxml2-utils librsvg2-bin libpng-dev libstb-dev  # libpng-dev: herd::maps PNG images too; libstb-dev: BMP, GIF, TGA
  libjpeg62-turbo-dev libjpeg-turbo-progs  # herd::maps JPEG images; cjpeg/djpeg: the JPEG tests' encoder and oracle
  zlib1g-dev chromium ffmpeg  # herd view (map images), its browser tests, herd render --video
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-distributed
  python3-matplotlib  # the Python package (docs/python.md): /usr/bin/python3, its numpy, tests, dask, plots
  libnanoflann-dev  # herd::control: k-d tree neighbour search of Stroembom herds (header-only)
  ompl-demos)  # ompl_benchmark_statistics: herd bench-plan logs into Planner Arena databases (tested)
herd_install_deps() { herd_install_debs "${HERD_DEBS[@]}"; }
# Installs the given Debian packages that are missing (scripts/fuzz adds clang and its fuzzer runtime).
herd_install_debs() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "herd: installing missing Debian packages: ${missing[*]}" >&2
  local SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "herd: need root or sudo to install: ${missing[*]}" >&2; exit 2; }
    SUDO=sudo
  fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq >&2
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}
# A compiler cache where one is installed (optional, never installed here): rebuilds of unchanged sources, also in a
# fresh clone elsewhere, come from the cache (CCACHE_BASEDIR makes its keys independent of the clone's path).
# HERD_CCACHE=0 turns it off. CMake reads the launcher from the environment when it first configures a build dir.
if [ "${HERD_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
  export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"  # -g builds (sanitizers) hit across clone paths too
fi
