#!/usr/bin/env bash
# Installs egom2p to a temporary prefix, builds tests/plugins/imu against the installed CMake
# package, checks that the installed binary loads and lists it through --plugin, EGOM2P_PLUGINS
# and the config key `plugins:`, and runs the pipeline on IMU recordings of the generic layout:
# curate, tokenizer train, tokenize, train, predict and eval, with nothing of imu outside its folder.
# Usage: run_plugin_test.sh <egom2p build dir> <scratch dir> <plugin source dir> <egom2p source dir>
set -euo pipefail
build=$1 work=$2 src=$3 root=$4
fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j "$(nproc)" > "$work/build.log" || { cat "$work/build.log"; fail "plugin build"; }
so="$work/build/libegom2p_imu.so"
bin="$work/prefix/bin/egom2p"
[[ -f $so ]] || fail "no $so"

out=$("$bin" --plugin "$so" modalities --profile tiny)
echo "$out"
line=$(grep -E '^  imu ' <<<"$out" | head -1) || fail "--plugin: imu not listed"
[[ $line =~ sequence\ 60@30\ +6\ +-\ 30\ +30\ +256\ +(.*)$ ]] || fail "unexpected imu row: $line"
[[ ${BASH_REMATCH[1]} == "$(readlink -f "$so")" ]] || fail "origin '${BASH_REMATCH[1]}' is not $so"
grep -qE '^  rgb ' <<<"$out" || fail "built-ins missing from the installed binary"

EGOM2P_PLUGINS="$so" "$bin" modalities --profile base | grep -qE '^  imu +sequence' \
  || fail "EGOM2P_PLUGINS: imu not listed"

# The config key, relative to the config file; the plugin's own section is validated.
mkdir -p "$work/cfg"
cp "$so" "$work/cfg/libegom2p_imu.so"
printf 'plugins: [libegom2p_imu.so]\nmodalities:\n  imu:\n    frames: 120\n' > "$work/cfg/run.yaml"
"$bin" config check "$work/cfg/run.yaml" | grep -A3 '  imu:' | grep -q 'frames: 120' \
  || fail "plugins: config key did not load imu"
printf 'plugins: [libegom2p_imu.so]\nmodalities:\n  imu:\n    frmaes: 120\n' > "$work/cfg/typo.yaml"
set +e
msg=$("$bin" config check "$work/cfg/typo.yaml" 2>&1); rc=$?
set -e
[[ $rc == 2 && $msg == *"typo.yaml:4:5: modalities.imu.frmaes: unknown key; did you mean 'frames'?"* ]] \
  || fail "plugin section not validated (rc $rc): $msg"

# Without the plugin, its section is an unknown key.
set +e
msg=$("$bin" config check <(printf 'modalities:\n  imu:\n    frames: 60\n') 2>&1); rc=$?
set -e
[[ $rc == 2 && $msg == *"modalities.imu: unknown key"* ]] || fail "imu accepted without plugin: $msg"
# A plugin that registers a built-in's name is refused, naming both libraries.
dup_src="$(dirname "$src")/duplicate"
cmake -S "$dup_src" -B "$work/dup" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/dup-configure.log"
cmake --build "$work/dup" > "$work/dup-build.log" || { cat "$work/dup-build.log"; fail "duplicate build"; }
set +e
msg=$("$bin" --plugin "$work/dup/libegom2p_duplicate_rgb.so" modalities 2>&1); rc=$?
set -e
[[ $rc != 0 && $msg == *"modality 'rgb' registered twice: by "*"libegom2p_modality_rgb.so"*"libegom2p_duplicate_rgb.so"* ]] \
  || fail "duplicate registration not refused (rc $rc): $msg"

# ---- the pipeline on IMU recordings (generic layout: recording.yaml, imu.csv, trajectory.csv) ----
export EGOM2P_PLUGINS="$so"
data="$work/imu_data/imu_walks"
for r in 0 1 2 3 4; do
  rec="$data/walk$r"
  mkdir -p "$rec"
  echo "depth_scale: 1000" > "$rec/recording.yaml"
  # 100 Hz accelerometer + gyroscope of a walk: a 2 Hz step rhythm, phase by recording.
  awk -v r=$r 'BEGIN { print "t,ax,ay,az,gx,gy,gz"; pi = 3.14159265;
    for (i = 0; i <= 700; ++i) { t = i / 100; w = 2 * pi * 2 * t + r;
      printf "%.2f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t, sin(w), 0.5 * cos(w), 9.81 + 0.3 * sin(2 * w),
             0.1 * sin(w / 2), 0.2 * cos(w), 0.05 * r } }' > "$rec/imu.csv"
  # 30 Hz poses walking forward (t tx ty tz qx qy qz qw), turning slowly about y.
  awk -v r=$r 'BEGIN { print "t,tx,ty,tz,qx,qy,qz,qw";
    for (i = 0; i <= 210; ++i) { t = i / 30; a = 0.05 * t * (r + 1);
      printf "%.4f,%.5f,%.5f,%.5f,0,%.6f,0,%.6f\n", t, 0.2 * sin(a), 0.02 * sin(12.566 * t), 1.2 * t, sin(a / 2), cos(a / 2) } }' \
    > "$rec/trajectory.csv"
done
out=$("$bin" curate --config "$root/configs/curate/generic.yaml" --set curate.input="$work/imu_data" \
      --set curate.input_holds_datasets=true --set curate.val_recordings=[walk4] --set curate.val_fraction=0 \
      --set out="$work/clips" 2>&1) || fail "curate: $out"
grep -q 'imu_walks: 5 recordings, 0 failed; 15 clips written' <<<"$out" || fail "curate: $out"
clip="$work/clips/imu_walks/train/walk0_000000"
[[ -f $clip/imu.csv && -f $clip/cam.csv ]] || fail "no imu.csv / cam.csv in $clip"
head -1 "$clip/imu.csv" | grep -qx 't,c0,c1,c2,c3,c4,c5' || fail "imu.csv header: $(head -1 "$clip/imu.csv")"
# Sample 3 of the clip is t = 0.1 s of the recording: the source row of t = 0.10 exactly.
awk -F, 'NR == 5 { if ($1 != 0.1 || ($2 - sin(2 * 3.14159265 * 2 * 0.1)) ^ 2 > 1e-8) exit 1 }' "$clip/imu.csv" \
  || fail "imu.csv row 4: $(sed -n 5p "$clip/imu.csv")"

steps="--set train.steps=6 --set train.checkpoint_every=3 --set train.val_every=0 --set train.log_every=3 --set train.batch_size=4"
for m in imu cam; do
  out=$("$bin" tokenizer train --config "$root/configs/tokenizers/cam_tiny.yaml" --set tokenizer.modality=$m \
        --set tokenizer.clips="$work/clips" --set tokenizer.datasets=[] --set out="$work/tok/$m" $steps 2>&1) \
    || fail "tokenizer train $m: $out"
  [[ -f $work/tok/$m/tokenizer.pt ]] || fail "no $m tokenizer.pt"
done
out=$("$bin" tokenize --config "$root/configs/tokenize/synth.yaml" --set tokenize.clips="$work/clips" \
      --set "tokenize.tokenizers=[$work/tok/imu,$work/tok/cam]" --set out="$work/tokens" 2>&1) || fail "tokenize: $out"
"$bin" tokenize --info "$work/tokens" | grep -qE '^ *imu ' || fail "tokenize --info: no imu"
out=$("$bin" train --config "$root/configs/pretrain/tiny.yaml" --set pretrain.tokens="$work/tokens" --set out="$work/pt" \
      --set model.dim=32 --set model.encoder_layers=1 --set model.decoder_layers=1 --set sampler.input_budget=16 \
      --set sampler.target_budget=16 --set train.steps=3 --set train.batch_size=4 --set train.warmup_steps=1 \
      --set train.val_every=0 --set train.checkpoint_every=3 --set pretrain.val_batches=1 2>&1) || fail "train: $out"
grep -q 'loss_imu' "$work/pt/train_log.csv" || fail "train_log.csv has no loss_imu"
out=$("$bin" predict --checkpoint "$work/pt" --input "$clip" --target imu --conditions cam --out "$work/pred" 2>&1) \
  || fail "predict: $out"
[[ -f $work/pred/imu.npy && -f $work/pred/clips/imu_walks/train/walk0_000000/imu.csv ]] || fail "predict wrote: $(ls -R "$work/pred")"
out=$("$bin" eval --config "$root/configs/eval/synth.yaml" --set eval.checkpoint="$work/pt" --set eval.clips="$work/clips" \
      --set 'eval.tasks=[cam->imu]' --set eval.split=val --set eval.max_clips=3 --set eval.sequence_samples=2 \
      --set eval.out="$work/eval" 2>&1) || fail "eval: $out"
for row in '### cam->imu (3 clips)' '| per-clip mean |' 'mse' 'rmse'; do
  grep -qF -- "$row" <<<"$out" || fail "eval: no '$row' in: $out"
done
out=$("$bin" metrics clips --modality imu --gt "$work/clips/imu_walks/train" --pred "$work/pred/clips/imu_walks/train" 2>&1) \
  || fail "metrics clips: $out"
grep -q 'metrics imu: mean over clips:  mse ' <<<"$out" || fail "metrics clips: $out"
echo "plugin test passed"
