#!/usr/bin/env bash
# The README's test command: installs what is missing, builds (Release, with tests), and runs
# every test, unit and slow (`ctest -L unit` / `-L slow` to pick one group).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"
export EGOM2P_BUILD_DIR="$build_dir"
bash "$here/scripts/setup.sh"
ctest --test-dir "$build_dir" --output-on-failure -j "${EGOM2P_JOBS:-$(nproc)}" "$@"
