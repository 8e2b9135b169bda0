#!/usr/bin/env bash
# The repository describes the product as it is: no work-history labels (an S and a number), no diary
# phrasing ("on a slow day", "until now"), no issue numbers, no citations of files outside it.
# Prints each offending line and exits 1; run by .ci/run.
# Usage: scripts/check_history.sh [repository root]
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
patterns=(
  '\bS[0-9]{1,3}\b'                          # a work-history label
  '\b(this|last|next|previous) session\b'
  '\b(slow|quiet|busy) day\b'
  '\buntil now\b|\bthis time\b|\bmeasured later\b|\bfor the first time\b'
  '\bissues? #?[0-9]+\b'
  '\bDESIGN [0-9]|shared/DESIGN'
)
# Text the project writes; test fixtures and this script are not prose of the product. Outside a
# git work tree (a folder of files), every such file under the root.
if git -C . rev-parse --is-inside-work-tree > /dev/null 2>&1 && [[ $(git rev-parse --show-toplevel) == "$PWD" ]]; then
  mapfile -t files < <(git ls-files -- '*.md' '*.yaml' '*.h' '*.cpp' '*.cmake' '*.txt' '*.sh' '*.py' \
                       ':!:tests/fixtures/**' ':!:scripts/check_history.sh')
else
  mapfile -t files < <(find . -type f \( -name '*.md' -o -name '*.yaml' -o -name '*.h' -o -name '*.cpp' \) | sort)
fi
[[ ${#files[@]} -gt 0 ]] || { echo "check_history: no files under $root" >&2; exit 2; }
status=0
for p in "${patterns[@]}"; do
  if grep -nIE -- "$p" "${files[@]}"; then status=1; fi
done
if [[ $status != 0 ]]; then
  echo "check_history: the lines above speak of the project's history, not the product" >&2
fi
exit $status
