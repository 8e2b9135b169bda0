#!/usr/bin/env bash
# Installs the Debian packages egom2p needs (when missing), then configures and builds.
# Idempotent: a machine that already has everything skips apt entirely.
#   scripts/setup.sh            install + configure + build (Release, build/)
#   scripts/setup.sh --deps     install only
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"

packages=(
  build-essential cmake ccache pkg-config
  libtorch-dev libopenblas0-pthread libgloo-dev
  libeigen3-dev libopencv-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev ffmpeg
  libyaml-cpp-dev libfmt-dev catch2 libcli11-dev zlib1g-dev
  # for tests only: they check that files egom2p exports load in PyTorch (/usr/bin/python3),
  # and that the sources are formatted
  python3-torch python3-numpy clang-format unzip
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all ${#packages[@]} packages present" >&2
fi

if [[ "${1:-}" == "--deps" ]]; then exit 0; fi

jobs="${EGOM2P_JOBS:-$(nproc)}"
# EGOM2P_REALDATA_DIR (as scripts/real_data_and_benchmarks.sh reads it): the real recordings the
# tests read, for a clone that does not sit beside ../shared.
realdata_arg=()
if [[ -n "${EGOM2P_REALDATA_DIR:-}" ]]; then realdata_arg=(-DEGOM2P_REALDATA_DIR="$EGOM2P_REALDATA_DIR"); fi
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE="${EGOM2P_BUILD_TYPE:-Release}" "${realdata_arg[@]}" >&2
cmake --build "$build_dir" -j "$jobs" >&2
