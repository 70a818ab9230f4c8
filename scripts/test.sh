#!/usr/bin/env bash
# Configure, build and run the unit tests, run a subset again under ASan + UBSan and fuzz the
# readers and the command (scripts/sanitize.sh; CGAL_WM_SANITIZE=0 skips that step), then check
# that an installed copy of the library can be consumed through find_package().
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/common.sh
source scripts/common.sh

step="package check"
trap 'printf "\ntest.sh: FAILED during %s\n" "$step" >&2' ERR

ensure_packages

build="$CGAL_WM_BUILD_ROOT/test"
prefix="$build/install-prefix"
consumer="$CGAL_WM_BUILD_ROOT/consumer"

consumer_args=()
if command -v ccache >/dev/null 2>&1; then
  consumer_args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

step="configure"
log "configuring in $build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release

step="build"
log "building"
cmake --build "$build" -j"$CGAL_WM_JOBS"

step="unit tests"
log "running unit tests"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"

# The sanitizer and fuzzing step (scripts/sanitize.sh: ASan + UBSan on the fast unit tests and
# the command's contract tests, then each fuzz target for CGAL_WM_FUZZ_SECONDS); about 25
# minutes of CI's 90 on 2 cores. CGAL_WM_SANITIZE=0 skips it.
if [[ "${CGAL_WM_SANITIZE:-1}" != 0 ]]; then
  step="sanitizers and fuzzing"
  log "sanitizer and fuzzing step (scripts/sanitize.sh)"
  bash scripts/sanitize.sh
else
  log "sanitizer and fuzzing step skipped (CGAL_WM_SANITIZE=0)"
fi

step="install"
log "installing into $prefix"
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix"

step="consumer configure"
log "configuring the consumer project in $consumer"
cmake -S test/consumer -B "$consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${consumer_args[@]}"

step="consumer build"
log "building the consumer project"
cmake --build "$consumer" -j"$(nproc)"

step="consumer run"
log "running the consumer"
"$consumer/app"

trap - ERR
printf '\ntest.sh: OK (unit tests passed, installed package usable)\n'
