#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs the longest path that
# works end to end today: the registered modality plugins with their token layouts, the fully
# resolved default config, the synthetic dataset generated and curated into clips, curation of
# the real recordings of ../shared/realdata (TUM RGB-D ground truth, Project Aria MPS trajectory
# + eye gaze), short trainings of the camera and gaze tokenizers with their quantization error
# on the real motion, and the runtime, generator and curation benchmarks of this machine.
# (It becomes `egom2p demo` once the pipeline lands.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EGOM2P_BUILD_DIR:-$here/build}"
export EGOM2P_BUILD_DIR="$build_dir"
bash "$here/scripts/setup.sh"
egom2p="$build_dir/app/egom2p"
realdata="${EGOM2P_REALDATA_DIR:-$here/../shared/realdata}"
runs="${EGOM2P_RUNS_DIR:-$here/runs/main_job}"

"$egom2p" --version
"$egom2p" modalities
"$egom2p" config check "$here/configs/default.yaml"

# The embedded synthetic dataset, curated into clips like any real recording.
"$egom2p" synth --config "$here/configs/synth/default.yaml" --out "$runs/synth"
"$egom2p" curate --config "$here/configs/curate/synth.yaml" \
  --set curate.input="$runs/synth" --set out="$runs/clips"

if [[ -d "$realdata" ]]; then
  # Recording folders of links to the real files (the files themselves stay where they are).
  rec="$runs/recordings"
  rm -rf "$rec"
  mkdir -p "$rec/tum/rgbd_dataset_freiburg1_xyz" "$rec/tum/rgbd_dataset_freiburg2_desk" \
           "$rec/aria/mps_sample/slam" "$rec/aria/mps_sample/eye_gaze"
  ln -s "$realdata/trajectories/tum_fr1_xyz_groundtruth.txt" "$rec/tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt"
  ln -s "$realdata/trajectories/tum_fr2_desk_groundtruth.txt" "$rec/tum/rgbd_dataset_freiburg2_desk/groundtruth.txt"
  ln -s "$realdata/trajectories/aria_mps_closed_loop_trajectory.csv" "$rec/aria/mps_sample/slam/closed_loop_trajectory.csv"
  ln -s "$realdata/trajectories/aria_mps_online_calibration.jsonl" "$rec/aria/mps_sample/slam/online_calibration.jsonl"
  ln -s "$realdata/gaze/aria_gen1_mps_general_eye_gaze.csv" "$rec/aria/mps_sample/eye_gaze/general_eye_gaze.csv"
  ln -s "$realdata/egocentric/aria_adt_sample/cad_extrinsics_T_cpf_sensor_gen1_DVT-L.csv" "$rec/aria/mps_sample/"
  "$egom2p" curate --config "$here/configs/curate/tum_rgbd.yaml" \
    --set curate.input="$rec/tum" --set out="$runs/clips" --set curate.val_fraction=0 \
    --set curate.val_recordings=[rgbd_dataset_freiburg2_desk]
  "$egom2p" curate --config "$here/configs/curate/aria_mps.yaml" \
    --set curate.input="$rec/aria" --set out="$runs/clips" --set curate.val_fraction=0
else
  echo "main_job: $realdata not found; skipping curation of the real recordings" >&2
fi

# Short runs of the camera and gaze tokenizers on the synthetic clips (the configs' full budget
# is ~11 min each), then their quantization error on real motion (TUM, Aria) they never saw.
for m in cam gaze; do
  "$egom2p" tokenizer train --config "$here/configs/tokenizers/${m}_tiny.yaml" \
    --set tokenizer.clips="$runs/clips" --set out="$runs/tokenizers/$m" \
    --set train.steps=400 --set train.val_every=0 --set train.checkpoint_every=200
  if [[ -d "$realdata" ]]; then
    "$egom2p" tokenizer eval --config "$here/configs/tokenizers/${m}_tiny.yaml" \
      --set out="$runs/tokenizers/$m" --data "$runs/clips" --split train \
      --set "tokenizer.datasets=[$([[ $m == cam ]] && echo tum_rgbd,aria || echo aria)]"
  fi
done

"$egom2p" bench runtime --config "$here/configs/default.yaml"
"$egom2p" bench synth --config "$here/configs/synth/default.yaml"
"$egom2p" bench curate --config "$here/configs/default.yaml"
