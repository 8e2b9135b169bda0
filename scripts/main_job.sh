#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs the longest path that
# works end to end today: the registered modality plugins with their token layouts, the fully
# resolved default config, and the runtime benchmark of this machine.
# (It becomes `egom2p demo` once the pipeline stages land.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"
export EGOM2P_BUILD_DIR="$build_dir"
bash "$here/scripts/setup.sh"
egom2p="$build_dir/app/egom2p"
"$egom2p" --version
"$egom2p" modalities
"$egom2p" config check "$here/configs/default.yaml"
"$egom2p" bench runtime --config "$here/configs/default.yaml"
