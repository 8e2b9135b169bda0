#!/usr/bin/env bash
# After the demo: curation of the real recordings of ../shared/realdata (TUM RGB-D ground truth,
# Project Aria MPS trajectory + eye gaze), short trainings of the four tokenizers with their
# quantization error on real motion and real frames, a short pretraining on synthetic + real
# clips, and the runtime, generator, curation, tokenizer, token-database, sampler and training
# benchmarks of this machine.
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

# Short runs of the four tokenizers on the synthetic clips (the configs' full budgets are ~14 min
# for cam / gaze and ~19 min for rgb / depth), then their error on real data they never saw:
# motion (TUM, Aria) for cam / gaze, real frames (ADL egocentric video, TUM RGB-D) for rgb / depth.
for m in cam gaze rgb depth; do
  steps=400
  [[ $m == rgb || $m == depth ]] && steps=40
  "$egom2p" tokenizer train --config "$here/configs/tokenizers/${m}_tiny.yaml" \
    --set tokenizer.clips="$runs/clips" --set out="$runs/tokenizers/$m" \
    --set train.steps=$steps --set train.val_every=0 --set train.checkpoint_every=200
  [[ -d "$realdata" ]] || continue
  case $m in
    cam|gaze)
      "$egom2p" tokenizer eval --config "$here/configs/tokenizers/${m}_tiny.yaml" \
        --set out="$runs/tokenizers/$m" --data "$runs/clips" --split train \
        --set "tokenizer.datasets=[$([[ $m == cam ]] && echo tum_rgbd,aria || echo aria)]" ;;
    rgb)
      "$egom2p" tokenizer eval --config "$here/configs/tokenizers/rgb_tiny.yaml" --set out="$runs/tokenizers/rgb" \
        --footage "$realdata/video/adl_P11_16frames_mjpeg.avi" \
        --footage "$realdata/rgbd/open3d_single_pairs/TUM_color.png" ;;
    depth)
      "$egom2p" tokenizer eval --config "$here/configs/tokenizers/depth_tiny.yaml" --set out="$runs/tokenizers/depth" \
        --depth-scale 5000 --footage "$realdata/rgbd/open3d_single_pairs/TUM_depth.png" ;;
  esac
done

# Every clip (synthetic and real) through those tokenizers into the token database, its coverage
# table, and a short pretraining of the tiny EgoM2P model on it (the config's budget is ~10 min).
# The tokenizers were just retrained, so an earlier run's database is rebuilt, not continued.
rm -rf "$runs/tokens"
"$egom2p" tokenize --config "$here/configs/tokenize/synth.yaml" --set tokenize.clips="$runs/clips" \
  --set out="$runs/tokens" \
  --set "tokenize.tokenizers=[$runs/tokenizers/rgb,$runs/tokenizers/depth,$runs/tokenizers/gaze,$runs/tokenizers/cam]"
"$egom2p" tokenize --info "$runs/tokens"
"$egom2p" train --config "$here/configs/pretrain/tiny.yaml" --set pretrain.tokens="$runs/tokens" \
  --set out="$runs/pretrain" --set train.steps=40 --set train.val_every=0 --set train.checkpoint_every=20

"$egom2p" bench runtime --config "$here/configs/default.yaml"
"$egom2p" bench synth --config "$here/configs/synth/default.yaml"
"$egom2p" bench curate --modality rgb --config "$here/configs/default.yaml"
for m in cam gaze rgb depth; do "$egom2p" bench tokenizer --modality $m --config "$here/configs/default.yaml"; done
"$egom2p" bench tokendb --config "$here/configs/default.yaml" --tokens 1e8 --out "$runs/bench_tokendb"
"$egom2p" bench sampler --config "$here/configs/pretrain/tiny.yaml" --db "$runs/tokens"
"$egom2p" bench train --config "$here/configs/pretrain/tiny.yaml" --steps 3
