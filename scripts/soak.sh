#!/usr/bin/env bash
# Crash consistency of the commands that write outputs: `curate`, `tokenize` and `train` are
# killed with SIGKILL at random (seeded) moments, and started again, until they finish; then
#  - after every kill, each file under its final name (not a `.NAME.tmp-*` temporary) equals
#    the uninterrupted run's file of that name: nothing half-written is ever visible;
#  - the finished outputs equal the uninterrupted run's (the clip store and the token database
#    file for file, `tokenize --verify` passing; the final checkpoint and weights byte for byte);
#  - a full disk (a file size limit) and a read-only output folder end in a clear error and leave
#    the earlier outputs intact; a second process writing the same output folder is refused.
#   scripts/soak.sh [--kills N] [--seed S] [--work DIR] [--keep]
# N kills per command (default 20); S seeds the kill times (default 1). Needs a built
# build/app/egom2p (EGOM2P_BUILD_DIR). CI runs a short form: --kills 3.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
egom2p="${EGOM2P_BUILD_DIR:-$here/build}/app/egom2p"
kills=20
seed=1
work=""
keep=0
while (($#)); do
  case "$1" in
    --kills) kills="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "soak: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -x "$egom2p" ]] || { echo "soak: $egom2p: not built" >&2; exit 2; }
if [[ -z "$work" ]]; then work="$(mktemp -d)"; fi
mkdir -p "$work"
if ((!keep)); then trap 'rm -rf "$work"' EXIT; fi
RANDOM=$seed
export OMP_NUM_THREADS=1
failures=0
fail() { echo "soak: FAIL: $*" >&2; failures=$((failures + 1)); }

# Files that change from run to run by design: logs with timings, TensorBoard events, summaries.
volatile='(train_log\.csv|curate_summary\.yaml|tokenize_summary\.yaml|events\.out\.tfevents.*|.*\.log)$'

# Whether two files hold the same: bytes; a config that names its own folder, with that name
# swapped; LibTorch's optimizer archive, whose state is keyed by tensor addresses, by the
# multiset of its tensors' bytes.
same_content() {
  local a="$1" b="$2" a_root="$3" b_root="$4"
  cmp -s "$a" "$b" && return 0
  case "$a" in
    *.yaml) cmp -s <(sed "s|$a_root|ROOT|g" "$a") <(sed "s|$b_root|ROOT|g" "$b") ;;
    */optimizer.pt) cmp -s <(tensor_hashes "$a") <(tensor_hashes "$b") ;;
    *) return 1 ;;
  esac
}
tensor_hashes() {
  local d
  d="$(mktemp -d)"
  (cd "$d" && unzip -q "$1" && find . -path '*/data/*' -type f -exec sha256sum {} + | cut -d' ' -f1 | sort)
  rm -rf "$d"
}

# A token database's manifest records its progress (`complete: false` and the counts so far)
# while tokenize runs: mid-run it must be a whole manifest that egom2p reads, not the final one.
readable_progress() {
  local f="$1"
  [[ "$(basename "$f")" == manifest.yaml ]] && grep -q '^complete: false' "$f" &&
    "$egom2p" tokenize --info "$(dirname "$f")" >/dev/null 2>&1
}

# Every final-named file of $2 equals the file of that name in $1 (the uninterrupted run); a
# final-named file the reference lacks is reported (a pruned checkpoint also counts as extra).
check_visible() {
  local ref="$1" out="$2" what="$3" f rel
  [[ -d "$out" ]] || return 0
  while IFS= read -r -d '' f; do
    rel="${f#"$out"/}"
    [[ "$(basename "$rel")" == .* || "$rel" == */.* ]] && continue  # temporaries, staging folders
    [[ "$rel" =~ $volatile ]] && continue
    if [[ ! -f "$ref/$rel" ]]; then
      [[ "$rel" =~ checkpoints/ ]] && continue  # an older checkpoint the reference has pruned
      fail "$what: $rel exists, but not in the uninterrupted run"
    elif ! same_content "$f" "$ref/$rel" "$out" "$ref" && ! { [[ "$what" == *kill* ]] && readable_progress "$f"; }; then
      fail "$what: $rel differs from the uninterrupted run's (half-written or not reproducible)"
    fi
  done < <(find "$out" -type f -print0)
}

# The finished tree equals the reference, both ways.
check_same_tree() {
  local ref="$1" out="$2" what="$3"
  check_visible "$ref" "$out" "$what"
  check_visible "$out" "$ref" "$what (reverse)"
}

# Runs "$@" (writing $out) again and again, killing it after a random delay in [0, $span) s,
# $kills times, then lets it finish; checks the visible files after each kill.
soak_command() {
  local what="$1" ref="$2" out="$3" span_ms="$4"
  shift 4
  local k=0 pid delay rc
  while ((k < kills)); do
    "$@" >"$work/$what.log" 2>&1 &
    pid=$!
    delay=$((RANDOM % span_ms))
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
    if kill -0 "$pid" 2>/dev/null; then
      kill -9 "$pid" 2>/dev/null || true
      wait "$pid" 2>/dev/null || true
      k=$((k + 1))
      check_visible "$ref" "$out" "$what after kill $k (at ${delay} ms)"
    else
      wait "$pid" || { rc=$?; cat "$work/$what.log" >&2; fail "$what exited $rc before its kills"; return; }
      # Finished before the kill: start over from scratch, so that the next kills land earlier.
      check_same_tree "$ref" "$out" "$what finished early"
      rm -rf "$out"
      span_ms=$((span_ms * 2 / 3 + 1))
    fi
  done
  "$@" >"$work/$what.log" 2>&1 || { cat "$work/$what.log" >&2; fail "$what did not finish after $kills kills"; }
  echo "soak: $what: $kills kills, resumed, finished"
}

# Milliseconds "$@" takes.
timed_ms() {
  local t0 t1
  t0=$(date +%s%N)
  "$@" >"$work/timed.log" 2>&1 || { cat "$work/timed.log" >&2; echo "soak: $1 $2 failed" >&2; exit 1; }
  t1=$(date +%s%N)
  echo $(((t1 - t0) / 1000000))
}

cfg="$here/configs"
"$egom2p" synth --config "$cfg/synth/default.yaml" --out "$work/synth" --set synth.full.recordings=2 \
  --set synth.full.seconds=6.5 --set synth.nogaze.recordings=0 --set synth.nodepth.recordings=0 \
  --set synth.noisy.recordings=0 >/dev/null

curate=("$egom2p" curate --config "$cfg/curate/synth.yaml" --set "curate.input=$work/synth"
  --set curate.val_recordings=[rec0001] --set curate.val_fraction=0 --set curate.stride_s=2)
curate_ms=$(timed_ms "${curate[@]}" --set "out=$work/ref/clips")
soak_command curate "$work/ref/clips" "$work/soak/clips" "$curate_ms" "${curate[@]}" --set "out=$work/soak/clips"
check_same_tree "$work/ref/clips" "$work/soak/clips" "curate, finished"

# Tokenizers (not soaked: trained once) and the database.
clips="$work/ref/clips"
"$egom2p" tokenizer train --config "$cfg/tokenizers/gaze_tiny.yaml" --set "tokenizer.clips=$clips" \
  --set "out=$work/tok/gaze" --set train.steps=4 --set train.val_every=0 >/dev/null 2>&1
"$egom2p" tokenizer train --config "$cfg/tokenizers/rgb_tiny.yaml" --set "tokenizer.clips=$clips" \
  --set "out=$work/tok/rgb" --set modalities.rgb.tokenizer.channels=8 --set train.steps=2 \
  --set train.batch_size=2 --set train.val_every=0 >/dev/null 2>&1
tokenize=("$egom2p" tokenize --config "$cfg/tokenize/synth.yaml" --set "tokenize.clips=$clips"
  --set "tokenize.tokenizers=[$work/tok/rgb,$work/tok/gaze]" --set tokenize.shard_clips=1
  --set tokenize.batch_size=1)
tokenize_ms=$(timed_ms "${tokenize[@]}" --set "out=$work/ref/tokens")
soak_command tokenize "$work/ref/tokens" "$work/soak/tokens" "$tokenize_ms" "${tokenize[@]}" \
  --set "out=$work/soak/tokens"
check_same_tree "$work/ref/tokens" "$work/soak/tokens" "tokenize, finished"
"$egom2p" tokenize --verify "$work/soak/tokens" >/dev/null || fail "tokenize --verify of the soaked database"

train=("$egom2p" train --config "$cfg/pretrain/tiny.yaml" --set "pretrain.tokens=$work/ref/tokens"
  --set model.dim=48 --set model.encoder_layers=1 --set model.decoder_layers=1
  --set sampler.input_budget=32 --set sampler.target_budget=32 --set train.batch_size=4
  --set train.val_every=0 --set pretrain.val_batches=1 --set train.steps=12 --set train.checkpoint_every=1
  --set train.keep_checkpoints=2 --set train.warmup_steps=1)
train_ms=$(timed_ms "${train[@]}" --set "out=$work/ref/run")
soak_command train "$work/ref/run" "$work/soak/run" "$train_ms" "${train[@]}" --set "out=$work/soak/run" --resume
check_same_tree "$work/ref/run" "$work/soak/run" "train, finished"

# A full disk: the clip store curated again, two of its clips gone, under a 16 KiB file size
# limit (SIGXFSZ ignored, so writes fail with EFBIG); then into a read-only folder (as an
# unprivileged user when this runs as root, whom permissions do not stop). Both must end in a
# clear error and leave the clips already there as they were.
partial_store() {
  cp -r "$work/ref/clips" "$1"
  find "$1" -mindepth 3 -maxdepth 3 -type d | sort | head -2 | xargs rm -rf
}
# A run that must fail ($2: its exit code) with an error in its log $3.
expect_clear_error() {
  local what="$1" rc="$2" log="$3"
  if ((rc == 0)); then
    fail "$what: the command succeeded"
  elif ! grep -q "error" "$log"; then
    fail "$what: no clear error (exit $rc): $(tail -2 "$log")"
  fi
  echo "soak: $what: exit $rc: $(grep -m1 -i "error" "$log" | cut -c1-160)"
}
partial_store "$work/full"
rc=0
(ulimit -f 16; trap '' XFSZ; exec "${curate[@]}" --set "out=$work/full") >"$work/full.log" 2>&1 || rc=$?
expect_clear_error "a full disk" "$rc" "$work/full.log"
check_visible "$work/ref/clips" "$work/full" "full disk"
partial_store "$work/readonly"
chmod -R a-w "$work/readonly"
as_user=()
if [[ $(id -u) -eq 0 ]]; then
  chmod a+rx "$work"
  as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
fi
rc=0
"${as_user[@]}" "${curate[@]}" --set "out=$work/readonly" >"$work/ro.log" 2>&1 || rc=$?
chmod -R u+w "$work/readonly"
expect_clear_error "a read-only folder" "$rc" "$work/ro.log"
check_visible "$work/ref/clips" "$work/readonly" "read-only folder"

# Two writers: a second run into the folder a first one is writing is refused.
"${train[@]}" --set "out=$work/two" --set train.steps=1000000 >"$work/two1.log" 2>&1 &
first=$!
for _ in $(seq 600); do [[ -f "$work/two/config.yaml" ]] && break; sleep 0.1; done  # written under the lock
rc=0
"${train[@]}" --set "out=$work/two" >"$work/two2.log" 2>&1 || rc=$?
kill -9 "$first" 2>/dev/null || true
wait "$first" 2>/dev/null || true
if ((rc == 0)) || ! grep -q "another process" "$work/two2.log"; then
  fail "two writers: the second train into one folder was not refused: $(tail -2 "$work/two2.log")"
fi
echo "soak: two writers: exit $rc: $(grep -m1 "another process" "$work/two2.log" | cut -c1-160)"

if ((failures)); then
  echo "soak: $failures failure(s)" >&2
  exit 1
fi
echo "soak: passed ($kills kills per command, seed $seed)"
