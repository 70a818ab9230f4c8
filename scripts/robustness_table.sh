#!/usr/bin/env bash
# Regenerates the robustness table of README.md: builds the robustness_table benchmark, runs it
# with the given arguments (default: the six shared meshes, two keys, both protocols; see
# benchmarks/robustness_table.cpp) and replaces the text between the robustness-table markers
# in README.md with the generated markdown. The JSON, markdown and SVG go to robustness/.
#   bash scripts/robustness_table.sh [MESH ...] [--keys K1,K2] [--protocols paper,benchmark] [--statistic S]
# CGAL_WM_JOBS sets the build parallelism (default: all cores).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=scripts/common.sh
source scripts/common.sh

ensure_packages

build="$CGAL_WM_BUILD_ROOT/bench"
log "configuring in $build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCGAL_WM_BUILD_TESTS=OFF -DCGAL_WM_BUILD_EXAMPLES=OFF \
  -DCGAL_WM_BUILD_BENCHMARKS=ON >/dev/null
log "building robustness_table"
cmake --build "$build" --target robustness_table -j"${CGAL_WM_JOBS:-$(nproc)}"

mkdir -p robustness
log "running robustness_table $*"
"$build/benchmarks/robustness_table" "$@" --out robustness/table --write-expected benchmarks/robustness_expected.txt

log "updating README.md"
python3 - robustness/table.md README.md <<'PY'
import sys
table, readme = open(sys.argv[1]).read(), open(sys.argv[2]).read()
begin, end = "<!-- robustness-table:begin -->\n", "<!-- robustness-table:end -->"
a, b = readme.index(begin) + len(begin), readme.index(end)
open(sys.argv[2], "w").write(readme[:a] + table + readme[b:])
PY
log "done: robustness/table.{json,md,svg}, README.md, benchmarks/robustness_expected.txt"
