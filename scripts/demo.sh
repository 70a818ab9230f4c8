#!/usr/bin/env bash
# The main job: mark the bundled model with a text message, attack the marked copy with
# noise, then detect the mark and read the message back, printing every result. Usage:
#   bash scripts/demo.sh [MODEL] [MESSAGE] [KEY]
# Outputs go to demo_output/ (the marked mesh and its record).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/common.sh
source scripts/common.sh

ensure_packages

build="$CGAL_WM_BUILD_ROOT/demo"
model="${1:-data/head.off}"
message="${2:-(c) ACME}"
key="${3:-demo-secret-key}"
out="demo_output"

log "configuring in $build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DCGAL_WM_BUILD_TESTS=OFF -DCGAL_WM_BUILD_BENCHMARKS=OFF \
  -DCGAL_WM_BUILD_EXAMPLES=ON
log "building the cgal_wm command"
cmake --build "$build" --target cgal_wm_cli -j"$(nproc)"

tool="$build/examples/cgal_wm"
mkdir -p "$out"
marked="$out/$(basename "${model%.*}")_marked.off"

log "cgal_wm info $model"
"$tool" info "$model"

# The head model is small (1487 vertices): at the paper's threshold T = 0.03 about 200 bits
# fit, depending on the key; T = 0.02 makes room for a 10-byte message.
log "cgal_wm embed $model $marked --key ... --message \"$message\" --threshold 0.02"
"$tool" embed "$model" "$marked" --key "$key" --message "$message" --threshold 0.02

log "cgal_wm detect $model $marked --key ... --record $marked.wmrec"
status=0
"$tool" detect "$model" "$marked" --key "$key" --record "$marked.wmrec" || status=$?

attacked="$out/$(basename "${model%.*}")_attacked.off"
log "cgal_wm attack noise $marked $attacked --amplitude 0.001 (uniform noise, 0.1% of the largest side)"
"$tool" attack noise "$marked" "$attacked" --amplitude 0.001 --seed 7

log "cgal_wm detect $model $attacked --key ... --record $marked.wmrec"
"$tool" detect "$model" "$attacked" --key "$key" --record "$marked.wmrec" || status=$?

decimated="$out/$(basename "${model%.*}")_decimated.off"
log "cgal_wm attack simplify / reorder / similarity $marked $decimated (half the vertices, shuffled, moved)"
"$tool" attack simplify "$marked" "$decimated" --keep 0.5
"$tool" attack reorder "$decimated" "$decimated.shuffled.off" --seed 7
"$tool" attack similarity "$decimated.shuffled.off" "$decimated" --seed 7
rm -f "$decimated.shuffled.off"

log "cgal_wm detect $model $decimated --key ... --record $marked.wmrec (registered and resampled automatically)"
"$tool" detect "$model" "$decimated" --key "$key" --record "$marked.wmrec" || status=$?

log "the noisy copy tested with a wrong key (expected: refused, the record's MAC does not verify)"
"$tool" detect "$model" "$attacked" --key "not-the-key" --record "$marked.wmrec" || true

if [[ $status -ne 0 ]]; then
  printf '\ndemo.sh: the watermark was NOT detected (exit %s)\n' "$status" >&2
  exit 1
fi
printf '\ndemo.sh: OK (message embedded; mark detected in the copy, after noise, and after decimation + similarity; outputs in %s/)\n' "$out"
