#!/usr/bin/env bash
# Robustness against an attacker's own tools: marks each MESH with each key through the
# cgal_wm command, attacks the marked copy with MeshLab's filters (meshlabserver under Xvfb)
# and OpenMesh's command-line tools, or with a plain script that knows nothing of the library
# (py_*: noise, quantization, saved as a float PLY), and detects through the command, as a
# user would. Not
# part of the tests: it needs Debian's `meshlab`, `xvfb`, `xauth` and `libopenmesh-apps`
# packages (installed when missing, as root or with sudo).
#
#   bash scripts/third_party_attacks.sh [--keys N] [--embed "OPTIONS"] [--message TEXT] [--out DIR]
#        [--attacks A,B,...] MESH...
#
# Prints one JSON line per (mesh, key, attack) and a markdown summary at the end; the copies
# stay in DIR (default third_party_output/). With --message every copy carries TEXT, and the
# summary also counts the copies whose text was read back.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/common.sh
export PYTHONPATH="$PWD/scripts${PYTHONPATH:+:$PYTHONPATH}" # off_mesh.py

keys=2 embed_opts="" message="" out=third_party_output only="" meshes=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --keys) keys="$2"; shift 2 ;;
    --embed) embed_opts="$2"; shift 2 ;;
    --message) message="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --attacks) only="$2"; shift 2 ;; # a comma-separated subset of the attacks below
    -*) echo "third_party_attacks.sh: unknown option $1" >&2; exit 2 ;;
    *) meshes+=("$1"); shift ;;
  esac
done
[[ ${#meshes[@]} -gt 0 ]] || { echo "usage: third_party_attacks.sh [--keys N] [--embed OPTS] [--message TEXT] [--out DIR] [--attacks A,B,...] MESH..." >&2; exit 2; }
message_opt=()
[[ -z $message ]] || message_opt=(--message "$message")

if [[ "${CGAL_WM_SKIP_PACKAGES:-0}" != 1 ]]; then
  CGAL_WM_REQUIRED_PACKAGES+=(meshlab xvfb xauth libopenmesh-apps)
  ensure_packages
fi
build="$CGAL_WM_BUILD_ROOT/third-party"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCGAL_WM_BUILD_TESTS=OFF -DCGAL_WM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target cgal_wm_cli >/dev/null
# attacks go through MeshLab; the marks and the verdicts through this command
cli="$build/examples/cgal_wm"
mkdir -p "$out"

json_get() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d.get(sys.argv[2]))' "$@"; }

# meshlab_script NAME DIAG OFF: writes the filter script of attack NAME for the mesh OFF (an
# OFF file, for its mean edge length) of diagonal DIAG.
meshlab_script() {
  local name="$1" diag="$2" off="$3" f="$out/$1.mlx"
  local cell; cell=$(python3 -c "print($diag*0.01)")
  python3 - "$name" "$diag" "$cell" "$off" > "$f" <<'PY'
import math, sys
from off_mesh import read_off
name, diag, cell = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
pts, faces = read_off(sys.argv[4])
nv = len(pts)
def mean_edge():
    edges = set()
    for f in faces:
        edges.update((min(a, b), max(a, b)) for a, b in zip(f, f[1:] + f[:1]))
    return sum(math.dist(pts[a], pts[b]) for a, b in edges) / len(edges)
edge = mean_edge() if name == "remesh" else 0.
def p(t, n, v, extra=""):
    return f'  <Param type="{t}" value="{v}" name="{n}"{extra}/>'
absp = lambda n, v: p("RichAbsPerc", n, v, f' min="0" max="{diag}"')
# quadric edge collapse to `perc` of the faces, with or without optimal vertex placement
def quadric(perc, optimal):
    return ("Simplification: Quadric Edge Collapse Decimation", [p("RichInt","TargetFaceNum",0), p("RichFloat","TargetPerc",perc), p("RichFloat","QualityThr",0.3), p("RichBool","PreserveBoundary","false"), p("RichFloat","BoundaryWeight",1), p("RichBool","PreserveNormal","false"), p("RichBool","PreserveTopology","false"), p("RichBool","OptimalPlacement","true" if optimal else "false"), p("RichBool","PlanarQuadric","false"), p("RichFloat","PlanarWeight",0.001), p("RichBool","QualityWeight","false"), p("RichBool","AutoClean","true"), p("RichBool","Selected","false")])
F = {
 "taubin10": ("Taubin Smooth", [p("RichFloat","lambda",0.5), p("RichFloat","mu",-0.53), p("RichInt","stepSmoothNum",10), p("RichBool","Selected","false")]),
 "taubin30": ("Taubin Smooth", [p("RichFloat","lambda",0.5), p("RichFloat","mu",-0.53), p("RichInt","stepSmoothNum",30), p("RichBool","Selected","false")]),
 "laplacian_cot3": ("Laplacian Smooth", [p("RichInt","stepSmoothNum",3), p("RichBool","Boundary","true"), p("RichBool","cotangentWeight","true"), p("RichBool","Selected","false")]),
 "quadric_1_2": quadric(0.5, True),
 "quadric_1_8": quadric(0.125, True),
 "quadric_1_8_noplace": quadric(0.125, False),
 "remesh": ("Remeshing: Isotropic Explicit Remeshing", [p("RichInt","Iterations",3), p("RichBool","Adaptive","false"), p("RichBool","SelectedOnly","false"), absp("TargetLen", edge), p("RichFloat","FeatureDeg",30), p("RichBool","CheckSurfDist","false"), absp("MaxSurfDist", 0.01 * diag), p("RichBool","SplitFlag","true"), p("RichBool","CollapseFlag","true"), p("RichBool","SwapFlag","true"), p("RichBool","SmoothFlag","true"), p("RichBool","ReprojectFlag","true")]),
 "butterfly": ("Subdivision Surfaces: Butterfly Subdivision", [p("RichInt","Iterations",1), absp("Threshold", 0), p("RichBool","Selected","false")]),
 "clustering_1pct": ("Simplification: Clustering Decimation", [absp("Threshold", cell), p("RichBool","Selected","false")]),
 "loop": ("Subdivision Surfaces: Loop", ['  <Param type="RichEnum" value="0" enum_val0="Loop" enum_val1="Enhance regularity" enum_val2="Enhance continuity" enum_cardinality="3" name="LoopWeight"/>', p("RichInt","Iterations",1), absp("Threshold", 0), p("RichBool","Selected","false")]),
 "midpoint": ("Subdivision Surfaces: Midpoint", [p("RichInt","Iterations",1), absp("Threshold", 0), p("RichBool","Selected","false")]),
 # point clouds: as many Poisson-disk samples as the mesh has vertices, twice as many random ones
 "poisson_disk": ("Poisson-disk Sampling", [p("RichInt","SampleNum",nv), absp("Radius", 0), p("RichInt","MontecarloRate",20), p("RichBool","SaveMontecarlo","false"), p("RichBool","ApproximateGeodesicDistance","false"), p("RichBool","Subsample","false"), p("RichBool","RefineFlag","false"), p("RichMesh","RefineMesh",0), p("RichBool","BestSampleFlag","true"), p("RichInt","BestSamplePool",10), p("RichBool","ExactNumFlag","false"), p("RichFloat","RadiusVariance",1)]),
 "montecarlo": ("Montecarlo Sampling", [p("RichInt","SampleNum",2 * nv), p("RichBool","Weighted","false"), p("RichBool","PerFaceNormal","false"), p("RichFloat","RadiusVariance",1), p("RichBool","ExactNum","true"), p("RichBool","EdgeSampling","false")]),
}
title, params = F[name]
print('<!DOCTYPE FilterScript>\n<FilterScript>\n <filter name="%s">\n%s\n </filter>\n</FilterScript>' % (title, "\n".join(params)))
PY
  printf '%s' "$f"
}

# plain_attack NAME MARKED COPY: the py_* attacks, on the marked OFF file, written to COPY as
# an ASCII PLY of float coordinates; the random numbers are seeded by COPY's file name.
#   py_noise_side_X      uniform noise in [-a, a] per coordinate, a = X % of the largest side
#   py_noise_centroid_X  the same with a = X % of the mean distance to the centroid
#   py_quantize_B        every coordinate rounded onto 2^B levels of the largest side
plain_attack() {
  python3 - "$@" <<'PY'
import math, os, random, sys
from off_mesh import read_off
name, src, dst = sys.argv[1][3:], sys.argv[2], sys.argv[3]
P, F = read_off(src)
nv, nf = len(P), len(F)
lo = [min(p[c] for p in P) for c in range(3)]
side = max(max(p[c] for p in P) - lo[c] for c in range(3))
rng = random.Random(os.path.basename(dst))
def noise(a): return [[x + rng.uniform(-a, a) for x in p] for p in P]
if name.startswith("noise_side_"):
    P = noise(float(name[11:]) / 100 * side)
elif name.startswith("noise_centroid_"):
    g = [sum(p[c] for p in P) / nv for c in range(3)]
    P = noise(float(name[15:]) / 100 * sum(math.dist(p, g) for p in P) / nv)
elif name.startswith("quantize_"):
    s = side / (2 ** int(name[9:]) - 1)
    P = [[lo[c] + round((p[c] - lo[c]) / s) * s for c in range(3)] for p in P]
else:
    sys.exit("unknown plain attack " + sys.argv[1])
with open(dst, "w") as f:
    f.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (nv, nf))
    f.writelines("%.7g %.7g %.7g\n" % tuple(p) for p in P)
    f.writelines("%d %s\n" % (len(t), " ".join(map(str, t))) for t in F)
PY
}

# run_attack NAME DIAG MARKED COPY LOG: attack NAME (om_* are OpenMesh's tools, py_* plain
# scripts, the others MeshLab filters) of the marked OFF file into COPY.
run_attack() {
  local name="$1" diag="$2" marked="$3" copy="$4" log="$5" t="timeout 300"
  case "$name" in
    om_smooth_c0_10) $t OpenMesh-Smoothing -c 0 10 "$marked" "$copy" ;; # Laplacian, 10 iterations
    om_smooth_c1_10) $t OpenMesh-Smoothing -c 1 10 "$marked" "$copy" ;; # bi-Laplacian (C1)
    om_loop) $t OpenMesh-commandlineSubdivider -l 1 "$marked" "$copy" ;;
    om_sqrt3) $t OpenMesh-commandlineSubdivider -s 1 "$marked" "$copy" ;;
    om_butterfly) $t OpenMesh-commandlineSubdivider -B 1 "$marked" "$copy" ;;
    om_quadric_1_8) $t OpenMesh-commandlineDecimater -M Q -n 0.125 -i "$marked" -o "$copy" ;; # halfedge collapses
    py_*) plain_attack "$name" "$marked" "$copy" ;; # a few seconds, no tool to hang
    *) $t xvfb-run -a meshlabserver -i "$marked" -o "$copy" -s "$(meshlab_script "$name" "$diag" "$marked")" ;;
  esac > "$log" 2>&1
}

attacks=(taubin10 taubin30 laplacian_cot3 quadric_1_2 quadric_1_8 quadric_1_8_noplace clustering_1pct remesh loop
  midpoint butterfly poisson_disk montecarlo om_smooth_c0_10 om_smooth_c1_10 om_loop om_sqrt3 om_butterfly om_quadric_1_8
  py_noise_side_0.45 py_noise_centroid_0.5 py_quantize_8 py_quantize_7)
if [[ -n $only ]]; then
  IFS=, read -r -a attacks <<< "$only"
fi
results="$out/results.jsonl"
: > "$results"
for mesh in "${meshes[@]}"; do
  base=$(basename "${mesh%.*}")
  "$cli" info "$mesh" --json > "$out/$base.info.json"
  diag=$(json_get "$out/$base.info.json" diagonal)
  for ((k = 1; k <= keys; ++k)); do
    key="third-party-$k"
    marked="$out/$base.k$k.off"
    # shellcheck disable=SC2086
    "$cli" embed "$mesh" "$marked" --key "$key" --json --quiet "${message_opt[@]}" $embed_opts > "$out/$base.k$k.embed.json"
    for a in "${attacks[@]}"; do
      copy="$out/$base.k$k.$a.ply"
      status=ok
      run_attack "$a" "$diag" "$marked" "$copy" "$out/$base.k$k.$a.log" || status=attack_failed
      [[ -s "$copy" ]] || status=attack_failed
      det="$out/$base.k$k.$a.detect.json"
      rc=0
      if [[ $status == ok ]]; then
        "$cli" detect "$mesh" "$copy" --key "$key" --record "$marked.wmrec" --json --quiet > "$det" 2> "$det.err" || rc=$?
        [[ $rc -le 1 ]] || status="detect_error: $(head -c 200 "$det.err")"
      fi
      python3 - "$base" "$k" "$a" "$status" "$det" "$message" >> "$results" <<'PY'
import json, sys
base, k, a, status, det, message = sys.argv[1:7]
row = {"mesh": base, "key": int(k), "attack": a, "status": status}
if status == "ok":
    d = json.load(open(det))
    row.update({x: d.get(x) for x in ("detected", "correlation", "p_value", "bits", "erased")})
    if message:
        row["message_read"] = d.get("message") == message
print(json.dumps(row))
PY
      tail -1 "$results"
    done
  done
done

python3 - "$results" <<'PY'
import json, sys, collections
rows = [json.loads(l) for l in open(sys.argv[1])]
by = collections.defaultdict(list)
for r in rows: by[r["attack"]].append(r)
with_message = any("message_read" in r for r in rows)
print("\n| attack (om_: OpenMesh, py_: plain script, else MeshLab) | detected (p ≤ 1e-6) | mean correlation | worst p |"
      + (" message read |\n|---|---|---|---|---|" if with_message else "\n|---|---|---|---|"))
for a, rs in by.items():
    ok = [r for r in rs if r["status"] == "ok"]
    det = sum(1 for r in ok if r["detected"])
    mc = sum(r["correlation"] for r in ok) / len(ok) if ok else float("nan")
    wp = max((r["p_value"] for r in ok), default=float("nan"))
    err = len(rs) - len(ok)
    read = f" {sum(1 for r in ok if r.get('message_read'))}/{len(rs)} |" if with_message else ""
    print(f"| {a} | {det}/{len(rs)}{' (' + str(err) + ' errors)' if err else ''} | {mc:.3f} | {wp:.2g} |{read}")
PY
