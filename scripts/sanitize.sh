#!/usr/bin/env bash
# The sanitizer and fuzzing step of CI (scripts/test.sh runs it after the unit tests unless
# CGAL_WM_SANITIZE=0). The subset, chosen to fit CI (2 cores, 90 minutes in all):
#  1. with clang, AddressSanitizer + UndefinedBehaviorSanitizer (-O1, every report fatal, leaks
#     too): builds the fast subset of the unit tests (target cgal_wm_tests_fast: test_io,
#     test_record, test_payload, test_statistics, test_relaxation, test_pyramid,
#     test_pyramid_io; the long
#     watermark, detection and registration tests are left to the plain build), the cgal_wm
#     command and the four libFuzzer targets of fuzz/ (the command is compiled once, for
#     itself and fuzz_options);
#  2. runs the fast unit tests and the command's contract tests (test/cli/cli_test.sh, which
#     runs test/cli/bad_input.sh) on the sanitized command;
#  3. runs each fuzz target for CGAL_WM_FUZZ_SECONDS (default 120) seconds on a seed corpus
#     made from the shared meshes and records (fuzz_mesh: inputs up to 16 KiB; fuzz_pyramid
#     edits a pyramid of its own and needs no seeds); any crash,
#     sanitizer report, leak or timeout (10 s an input) fails the step. The mutations follow
#     libFuzzer's seed CGAL_WM_FUZZ_SEED (default 1), so that a run explores the same inputs in
#     the same order on every machine (a faster one goes further along the same sequence) and a
#     finding can be replayed; CGAL_WM_FUZZ_SEED=0 draws a random seed, for fuzzing beyond CI.
# Without clang, the unit tests and the command are built with GCC's sanitizers and the
# fuzzing is skipped with a warning. CGAL_WM_FUZZ_SECONDS=0 skips the fuzzing.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/common.sh
source scripts/common.sh

if [[ "${CGAL_WM_SANITIZE:-1}" == 0 ]]; then
  log "sanitizers skipped (CGAL_WM_SANITIZE=0)"
  exit 0
fi
seconds="${CGAL_WM_FUZZ_SECONDS:-120}"
fuzz_seed="${CGAL_WM_FUZZ_SEED:-1}"
data="$(abs_path "${CGAL_WM_TEST_DATA_DIR:-../shared/data/meshes}")"
asan="$CGAL_WM_BUILD_ROOT/asan"
fuzz="$asan/fuzz"
# every report is fatal; float-cast-overflow stays recoverable only so that fuzz/ubsan.supp can
# suppress the one in CGAL's OFF scanner (halt_on_error makes any other one fatal too)
recover="-fno-sanitize-recover=all -fsanitize-recover=float-cast-overflow"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$CGAL_WM_ROOT/fuzz/ubsan.supp"
start=$SECONDS

if command -v clang++ >/dev/null 2>&1; then
  cxx=clang++
  sanitizers="address,undefined,fuzzer-no-link"
  targets=(cgal_wm_tests_fast cgal_wm_sanitized fuzz_mesh fuzz_record fuzz_pyramid fuzz_options)
  tool="$fuzz/cgal_wm"
  fuzzers=(-DCGAL_WM_BUILD_FUZZERS=ON)
else
  warn "clang++ not found: GCC's sanitizers, fuzzing skipped (install clang and libclang-rt-14-dev)"
  cxx=g++
  sanitizers="address,undefined"
  targets=(cgal_wm_tests_fast cgal_wm_cli)
  tool="$asan/examples/cgal_wm"
  fuzzers=()
  seconds=0
fi
san_flags="-fsanitize=$sanitizers $recover -fno-omit-frame-pointer"
log "building the fast unit tests, the command and the fuzz targets with $cxx, ASan + UBSan, in $asan"
cmake -S . -B "$asan" -DCMAKE_BUILD_TYPE=Release -DCGAL_WM_BUILD_BENCHMARKS=OFF "${fuzzers[@]}" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG $san_flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=${sanitizers%,fuzzer-no-link}" >/dev/null
cmake --build "$asan" -j"$CGAL_WM_JOBS" --target "${targets[@]}"
log "build: $((SECONDS - start)) s"
start=$SECONDS
log "running the sanitized unit tests (subset) and the command's contract tests"
"$asan/test/cgal_wm_tests_fast"
bash test/cli/cli_test.sh "$tool" "$CGAL_WM_ROOT/data/head.off"
log "sanitized tests: $((SECONDS - start)) s"

if [[ "$seconds" == 0 ]]; then
  exit 0
fi
start=$SECONDS

# seed corpora: small meshes (about 45 and 130 vertices, a few KiB) made from the shared ones,
# in every format (first byte = format), records of real embeddings (signed, with a message,
# and version 1), command lines
log "making the seed corpora"
seeds="$fuzz/seeds"
rm -rf "$seeds" && mkdir -p "$seeds/mesh" "$seeds/record" "$seeds/pyramid" "$seeds/options"
for m in head:0.03 fandisk:0.02; do
  keep="${m#*:}" m="${m%:*}"
  "$tool" attack simplify "$data/$m.off" "$seeds/$m.off" --keep "$keep" >/dev/null
  i=0
  for e in off ply obj stl ts; do
    [[ $e == off ]] || "$tool" attack noise "$seeds/$m.off" "$seeds/$m.$e" --amplitude 0 >/dev/null
    { printf "\\x$(printf %02x $i)"; cat "$seeds/$m.$e"; } >"$seeds/mesh/$m-$e"
    i=$((i + 1))
  done
done
"$tool" embed "$data/head.off" "$seeds/marked.off" --key k --quiet >/dev/null
"$tool" embed "$data/head.off" "$seeds/msg.off" --key k --message "(c) ACME" --threshold 0.02 --quiet >/dev/null
cp "$seeds/marked.off.wmrec" "$seeds/msg.off.wmrec" "$seeds/record/"
grep -v '^mac ' "$seeds/marked.off.wmrec" | sed 's/^cgal_wm-record 2$/cgal_wm-record 1/' >"$seeds/record/v1.wmrec"
opt() { # name, verb number (0 embed, 1 detect, 2 info), arguments...
  local f="$seeds/options/$1" a sep=""
  printf "\\x0$2" >"$f"
  shift 2
  for a in "$@"; do printf "$sep%s" "$a" >>"$f"; sep='\0'; done
}
opt embed 0 in.off out.off --key k --bits 100 --strength 0.1 --threshold 0.02 --coarse 40 --json
opt embed-rms 0 in.off out.off --key-file kf --rms 0.001 --record r.wmrec --open-loop
opt embed-msg 0 in.off out.ply --key k --message hello --quiet
opt detect 1 o.off s.off --key k --record r.wmrec --max-pfa 1e-6 --json --no-resampling
opt info 2 m.off --json
opt help 0 --help

run_fuzzer() { # target, extra libFuzzer options...
  local t="$1"; shift
  local corpus="$fuzz/corpus_$t" work="$fuzz/run_$t"
  mkdir -p "$corpus" "$work"
  log "fuzzing $t for $seconds s"
  (cd "$work" && "$fuzz/fuzz_$t" "$corpus" "$seeds/$t" -max_total_time="$seconds" -seed="$fuzz_seed" -timeout=10 \
     -rss_limit_mb=2048 -artifact_prefix="$fuzz/finding_$t-" -print_final_stats=1 "$@" 2>"$fuzz/fuzz_$t.log") || {
    tail -n 60 "$fuzz/fuzz_$t.log" >&2
    return 1
  }
  grep -E '^stat::number_of_executed_units|^Done' "$fuzz/fuzz_$t.log" || true
}
run_fuzzer mesh -max_len=16384
run_fuzzer record
run_fuzzer pyramid -max_len=4096
run_fuzzer options -close_fd_mask=1
log "fuzzing: $((SECONDS - start)) s"
