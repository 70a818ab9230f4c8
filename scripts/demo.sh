#!/usr/bin/env bash
# Build and run the pyramid demo. Arguments are passed to the demo unchanged.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/common.sh
source scripts/common.sh

ensure_packages

build="$CGAL_WM_BUILD_ROOT/demo"

log "configuring in $build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DCGAL_WM_BUILD_TESTS=OFF -DCGAL_WM_BUILD_BENCHMARKS=OFF \
  -DCGAL_WM_BUILD_EXAMPLES=ON
log "building pyramid_demo"
cmake --build "$build" --target pyramid_demo -j"$(nproc)"

log "running pyramid_demo $*"
exec "$build/examples/pyramid_demo" "$@"
