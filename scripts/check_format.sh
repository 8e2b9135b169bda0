#!/usr/bin/env bash
# Every C++ source is formatted by .clang-format (Debian's clang-format 14): prints the files
# that are not and exits 1. Without clang-format it skips (exit 77), except under CI=true.
# Fix with: git ls-files '*.cpp' '*.h' | xargs clang-format -i
# Usage: scripts/check_format.sh [repository root]
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
tool=$(command -v clang-format || command -v clang-format-14 || true)
if [[ -z $tool ]]; then
  echo "check_format: clang-format is not installed (scripts/setup.sh installs it)" >&2
  [[ ${CI:-} == true ]] && exit 1
  exit 77
fi
mapfile -t listed < <(git ls-files -- '*.cpp' '*.h' ':!:tests/fixtures/**')
files=()
for f in "${listed[@]}"; do [[ -f $f ]] && files+=("$f"); done  # not those deleted in the work tree
if ! report=$("$tool" --dry-run --Werror "${files[@]}" 2>&1); then
  names=$(grep -oE '^[^:]+:[0-9]+:[0-9]+: (error|warning)' <<<"$report" | cut -d: -f1 | sort -u || true)
  echo "${names:-$report}"
  echo "check_format: the files above are not clang-formatted" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
