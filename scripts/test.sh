#!/usr/bin/env bash
# The README's test command: installs what is missing, builds (Release, with tests), and runs
# every test, unit and slow (`ctest -L unit` / `-L slow` to pick one group), then reports the
# share of error paths the tests fed (scripts/error_coverage.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"
export EGOM2P_BUILD_DIR="$build_dir"
bash "$here/scripts/setup.sh"
# Every egom2p error the tests make records where it was made: the error-path report below.
sites="$build_dir/error_sites.log"
rm -f "$sites"
EGOM2P_ERROR_SITES="$sites" ctest --test-dir "$build_dir" --output-on-failure -j "${EGOM2P_JOBS:-$(nproc)}" "$@"
if [[ -f "$sites" ]]; then
  bash "$here/scripts/error_coverage.sh" "$sites" >"$build_dir/error_coverage.txt"
  sed -n '/^sites no test feeds/q;p' "$build_dir/error_coverage.txt"
  echo "error paths no test feeds: $build_dir/error_coverage.txt"
fi
