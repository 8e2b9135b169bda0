#!/usr/bin/env bash
# The README's first command: on a fresh Debian machine, installs what is missing, builds, and
# runs `egom2p demo`: the whole EgoM2P pipeline on the embedded synthetic data (synth -> curate ->
# the four tokenizers -> tokenize -> pretraining -> the benchmark tasks against the baselines ->
# a 4D reconstruction -> runs/demo/report.md and report.html). About 30 minutes on 2 cores after
# the build; `bash scripts/main_job.sh --quick` for about 10 (into runs/demo_quick). Arguments go
# to `egom2p demo`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"
export EGOM2P_BUILD_DIR="$build_dir"
bash "$here/scripts/setup.sh"
cd "$here"
"$build_dir/app/egom2p" --version
"$build_dir/app/egom2p" demo --config "$here/configs/demo.yaml" "$@"
