#!/usr/bin/env bash
# Runs several benchmark configs over several checkpoints and gathers the results into one
# table: <out>/all.csv (checkpoint,config,task,clips,method,metric,value) and <out>/all.md (each
# run's tables under a heading).
#   scripts/eval_matrix.sh --out runs/eval_matrix --configs "configs/eval/synth.yaml" \
#       --checkpoints "runs/pretrain/tiny runs/pretrain/tiny_long" [--egom2p build/app/egom2p] [-- --set eval.max_clips=16]
set -euo pipefail
egom2p=build/app/egom2p
out=""
configs=""
checkpoints=""
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --configs) configs="$2"; shift 2 ;;
    --checkpoints) checkpoints="$2"; shift 2 ;;
    --egom2p) egom2p="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "eval_matrix: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
[[ -n "$out" && -n "$configs" && -n "$checkpoints" ]] || { echo "eval_matrix: --out, --configs and --checkpoints are required" >&2; exit 2; }
[[ -x "$egom2p" ]] || { echo "eval_matrix: $egom2p is not an executable (build first, or pass --egom2p)" >&2; exit 2; }
mkdir -p "$out"
csv="$out/all.csv.tmp" md="$out/all.md.tmp"
echo "checkpoint,config,task,clips,method,metric,value" > "$csv"
echo "# egom2p eval matrix" > "$md"
for config in $configs; do
  for ckpt in $checkpoints; do
    name="$(basename "$ckpt")-$(basename "$config" .yaml)"
    echo "eval_matrix: $config on $ckpt" >&2
    "$egom2p" eval --config "$config" --set "eval.checkpoint=$ckpt" --set "eval.out=$out/$name" "${extra[@]}" > /dev/null
    tail -n +2 "$out/$name/eval.csv" | sed "s|^|$ckpt,$config,|" >> "$csv"
    { echo; echo "## $ckpt, $config"; echo; tail -n +3 "$out/$name/eval.md"; } >> "$md"
  done
done
mv "$csv" "$out/all.csv"
mv "$md" "$out/all.md"
echo "eval_matrix: $out/all.csv and $out/all.md"
