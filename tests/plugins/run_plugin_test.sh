#!/usr/bin/env bash
# Installs egom2p to a temporary prefix, builds tests/plugins/imu against the installed CMake
# package, and checks that the installed binary loads and lists it through --plugin,
# EGOM2P_PLUGINS and the config key `plugins:`.
# Usage: run_plugin_test.sh <egom2p build dir> <scratch dir> <plugin source dir>
set -euo pipefail
build=$1 work=$2 src=$3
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
echo "plugin test passed"
