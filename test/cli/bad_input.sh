#!/usr/bin/env bash
# Bad input of every kind the command is known to have mishandled, run through the command:
# each must exit with status >= 2 within a time limit (no hang, no signal), print exactly one
# line on stderr, leave no file behind and leave its inputs untouched.
# Usage: bad_input.sh PATH_TO_CGAL_WM DIR (DIR holds original.off, marked.off, marked.off.wmrec)
set -u
tool="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
dir="$2"
limit=60
failures=0
passes=0
cd "$dir" || exit 1
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT
fail() { failures=$((failures + 1)); echo "FAILED: $*" >&2; }

listing() { find . -mindepth 1 | LC_ALL=C sort | xargs -d '\n' cksum 2>/dev/null; find . -mindepth 1 | LC_ALL=C sort; }

# refused DESCRIPTION COMMAND...: status >= 2 (not a timeout or signal), one stderr line,
# the directory's files and their contents unchanged.
refused() {
  local what="$1"; shift
  local before after s lines
  before="$(listing)"
  timeout "$limit" "$@" >"$logs/out" 2>"$logs/err" </dev/null
  s=$?
  lines=$(wc -l <"$logs/err")
  after="$(listing)"
  if [[ $s -lt 2 || $s -ge 124 ]]; then fail "$what: exit status $s ($(head -c 200 "$logs/err"))"
  elif [[ $lines -ne 1 ]]; then fail "$what: $lines lines on stderr: $(head -c 300 "$logs/err")"
  elif [[ "$before" != "$after" ]]; then fail "$what: files changed"
  else passes=$((passes + 1)); fi
}

# meshes: OFF with scaled or replaced coordinates (awk), binary PLY with a NaN (dd)
scaled() { awk -v s="$1" 'NR==2{nv=$1} NR>2&&NR<=2+nv{printf "%.17g %.17g %.17g\n",$1*s,$2*s,$3*s;next}{print}' original.off; }
scaled 1e100 >big.off
scaled 1e-100 >tiny.off
awk 'NR==2{nv=$1} NR>2&&NR<=2+nv{k=NR-3;printf "%d %d %d\n",k,2*k,3*k;next}{print}' original.off >collinear.off
awk 'NR==2{nv=$1} NR>2&&NR<=2+nv{print "1 1 1";next}{print}' original.off >identical.off
printf 'OFF\n2000000000 2000000000 0\n0 0 0\n' >huge.off
printf 'OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n' >zeroedge.off
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n' >index.ply
# found by fuzz_mesh: a negative real face index (undefined behaviour in CGAL's OFF scanner)
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -3.59\n' >negative_index.off
# found by fuzz_mesh in CI: a face announcing 10^13 vertices (CGAL's reader allocated them)
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n9999999999999 0 1 2\n' >bigface.off
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n' >biglist.ply
# found by fuzz_mesh: a PLY property before any element (an empty vector's back() in CGAL's reader)
printf 'ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n0\n' >property_first.ply
# found by fuzz_mesh: a vertex coordinate of an integer type (a null pointer in CGAL's reader)
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty uint16 y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' >uint16.ply
"$tool" attack noise original.off nan.ply --amplitude 0 >/dev/null
header=$(($(grep -boa end_header nan.ply | cut -d: -f1) + 11))
nan_at() { printf '\x00\x00\x00\x00\x00\x00\xf8\x7f' | dd of="$1" bs=1 seek=$((header + 24 * $2)) conv=notrunc status=none; }
nan_at nan.ply 0
"$tool" attack noise marked.off suspect_nan.ply --amplitude 0 >/dev/null
nan_at suspect_nan.ply 100
mkdir adir
printf 'k1' >key.txt
: >empty_key.txt
sed 's/^strength .*/strength 0.16/' marked.off.wmrec >edited.wmrec
sed 's/^marked \(.*\)/marked \1abc/' marked.off.wmrec >junk.wmrec
sed 's/^vertices \(.*\)/vertices \1 12/' marked.off.wmrec >extra.wmrec
sed 's/^marked .*/marked many/' marked.off.wmrec >word.wmrec
sums="$(cksum original.off marked.off marked.off.wmrec)"

E=("$tool" embed original.off out.off --key k1 --quiet)
for m in big.off tiny.off collinear.off identical.off nan.ply huge.off zeroedge.off index.ply negative_index.off property_first.ply uint16.ply bigface.off biglist.ply adir missing.off; do
  refused "embed $m" "$tool" embed "$m" out.off --key k1 --quiet
done
# a suspect that is not a mesh is read again as a soup to be repaired: the same checks apply
# a point set needs points, and an extent
printf 'OFF\n0 0 0\n' >no_points.off
printf 'OFF\n3 0 0\n1 2 3\n1 2 3\n1 2 3\n' >one_point.off
printf '0 0 0\n1 2\n' >short_line.xyz
printf '# nothing\n' >empty.xyz
for m in huge.off bigface.off biglist.ply no_points.off one_point.off short_line.xyz empty.xyz; do
  refused "detect suspect $m" "$tool" detect original.off "$m" --key k1 --record marked.off.wmrec --quiet
done
for o in "--strength inf" "--strength 1e308" "--strength 0" "--strength -1" "--rms inf" "--rms nan" "--rms 0" \
         "--rms -0.001" "--bits -5" "--bits 0" "--bits 1e3" "--bits 18446744073709551617" "--coarse 0" \
         "--coarse -1" "--threshold nan" "--threshold 0.03x" "--message=" "--surface-rms 0" "--surface-rms nan" \
         "--surface-rms 0.2" "--rms 1e-4 --surface-rms 1e-4"; do
  # shellcheck disable=SC2086
  refused "embed $o" "${E[@]}" $o
done
refused "embed --key ''" "$tool" embed original.off out.off --key ""
refused "embed without a key" env -u CGAL_WM_KEY "$tool" embed original.off out.off
refused "embed --key-file of an empty file" "$tool" embed original.off out.off --key-file empty_key.txt
refused "embed --key-file missing" "$tool" embed original.off out.off --key-file nokey.txt
refused "embed --key and --key-file" "$tool" embed original.off out.off --key k --key-file key.txt
refused "record overwrites the output (./)" "${E[@]}" --record ./out.off
refused "record overwrites the output (sub/..)" "$tool" embed original.off adir/../out2.off --key k1 --record out2.off
refused "record overwrites the original" "${E[@]}" --record original.off
refused "output is the original through .." "$tool" embed original.off adir/../original.off --key k1
ln -s original.off link.off
refused "output is a link to the original" "$tool" embed original.off link.off --key k1
refused "record in a missing directory (no mesh left)" "${E[@]}" --record nodir/out.rec
refused "output in a missing directory" "$tool" embed original.off nodir/out.off --key k1 --quiet
# without --quiet, progress lines would show that the pyramid was built before the failure
refused "an unwritable output fails before the work" "$tool" embed original.off nodir/out.off --key k1
refused "an unwritable record fails before the work" "$tool" embed original.off out.off --key k1 --record nodir/r
refused "an unknown output format fails before the work" "$tool" embed original.off out.xyz --key k1
refused "attack output in a missing directory" "$tool" attack noise original.off nodir/out.off --amplitude 0.001
refused "output with an unknown extension" "$tool" embed original.off out.xyz --key k1 --quiet
refused "output is a directory" "$tool" embed original.off adir --key k1 --record r.rec --quiet

D=("$tool" detect original.off marked.off --key k1)
for r in edited.wmrec junk.wmrec extra.wmrec word.wmrec adir norecord.wmrec original.off; do
  refused "detect --record $r" "${D[@]}" --record "$r"
done
for p in nan 0 1 -1 inf 1e-06x; do
  refused "detect --max-pfa $p" "${D[@]}" --record marked.off.wmrec --max-pfa "$p"
done
refused "detect with another key" "$tool" detect original.off marked.off --key other --record marked.off.wmrec
refused "detect a NaN original" "$tool" detect nan.ply marked.off --key k1 --record marked.off.wmrec
refused "unknown verb" "$tool" frobnicate
refused "unknown option" "$tool" info original.off --frob
# found by fuzz_options: Boost's error message looped forever on an argument holding its placeholder
refused "an option named like a placeholder" "$tool" embed original.off out.off --key k1 -%original_token%
refused "info of a directory" "$tool" info adir
refused "info of a huge header" "$tool" info huge.off

# info tells what embed refuses, for the same reasons
for m in big.off tiny.off collinear.off identical.off nan.ply zeroedge.off; do
  if timeout "$limit" "$tool" info "$m" --json | grep -q '"watermarkable":false'; then passes=$((passes + 1))
  else fail "info $m says watermarkable"; fi
done
# non-finite suspect vertices are dropped and reported, detection runs on the rest
if timeout "$limit" "$tool" detect original.off suspect_nan.ply --key k1 --record marked.off.wmrec --json >nan.json &&
   grep -q '"dropped_vertices":1' nan.json && grep -q '"detected":true' nan.json; then passes=$((passes + 1))
else fail "a suspect with a NaN vertex is detected, the vertex dropped"; fi
# the key from a file, standard input and the environment
for how in "--key-file key.txt" "--key-file -"; do
  # shellcheck disable=SC2086
  if "$tool" detect original.off marked.off $how --record marked.off.wmrec <key.txt >/dev/null; then passes=$((passes + 1))
  else fail "detect $how"; fi
done
if CGAL_WM_KEY=k1 "$tool" detect original.off marked.off --record marked.off.wmrec >/dev/null; then passes=$((passes + 1))
else fail "detect with CGAL_WM_KEY"; fi
# a message that is not UTF-8 still gives valid JSON
if "$tool" embed original.off msg8.off --key k1 --message $'\xff\xfe ok' --quiet >/dev/null &&
   "$tool" detect original.off msg8.off --key k1 --record msg8.off.wmrec --json >msg8.json &&
   grep -q '"message":"' msg8.json; then passes=$((passes + 1))
else fail "detect --json with a non-UTF-8 message"; fi
# a legal 250-character OUTPUT name works
long="$(printf 'n%.0s' $(seq 1 246)).off"
if "$tool" embed original.off "$long" --key k1 --record long.rec --quiet >/dev/null && test -s "$long"; then passes=$((passes + 1))
else fail "embed to a 250-character name"; fi
# two runs writing the same OUTPUT at once leave a consistent pair
"$tool" embed original.off same.off --key ka --quiet >/dev/null &
"$tool" embed original.off same.off --key kb --quiet >/dev/null &
wait
if "$tool" detect original.off same.off --key ka --record same.off.wmrec >/dev/null 2>&1 ||
   "$tool" detect original.off same.off --key kb --record same.off.wmrec >/dev/null 2>&1; then passes=$((passes + 1))
else fail "concurrent embeds left a mesh and a record of different runs"; fi
# a full disk (only where a small tmpfs can be mounted)
if mkdir -p full && mount -t tmpfs -o size=64k tmpfs full 2>/dev/null; then
  refused "embed onto a full disk" "${E[@]::2}" original.off full/out.off --key k1 --quiet
  test -z "$(ls -A full)" || fail "full disk: files left behind"
  umount full
fi
rmdir full 2>/dev/null
# a SIGINT or SIGTERM during embed (or attack) leaves no temporary file and never half a pair:
# the mesh and its record are both in place and detected, or both absent. Each signal is sent
# to an embed of the model once subdivided, 0.3 s after the start and as soon as the first
# temporary file exists; `env` restores the default disposition of SIGINT, which a shell
# ignores in its background jobs.
"$tool" attack subdivide original.off fine.off >/dev/null
interrupted() { # SIGNAL WAIT_FOR_TEMPORARY(0|1) COMMAND...: runs COMMAND, sends SIGNAL, prints the status
  local sig="$1" poll="$2" pid; shift 2
  env --default-signal=INT "$@" >/dev/null 2>&1 &
  pid=$!
  if [[ $poll == 1 ]]; then
    while kill -0 "$pid" 2>/dev/null && ! compgen -G '.cgal_wm-*' >/dev/null; do sleep 0.002; done
  else
    sleep 0.3
  fi
  kill -s "$sig" "$pid" 2>/dev/null
  wait "$pid"
  echo $?
}
for sig in INT TERM; do
  for poll in 0 1; do
    rm -f sig.off sig.off.wmrec
    s=$(interrupted "$sig" "$poll" "$tool" embed fine.off sig.off --key k1 --quiet)
    what="embed interrupted by SIG$sig $([[ $poll == 1 ]] && echo once writing || echo after 0.3 s)"
    if [[ -n "$(find . -name '.cgal_wm-*')" ]]; then fail "$what: temporary files left behind"
    elif [[ -e sig.off && -e sig.off.wmrec ]]; then
      if [[ $s -ne 0 && $s -lt 128 ]] || ! "$tool" detect fine.off sig.off --key k1 --record sig.off.wmrec >/dev/null 2>&1
      then fail "$what: status $s, the pair in place is not a valid one"; else passes=$((passes + 1)); fi
    elif [[ -e sig.off || -e sig.off.wmrec ]]; then fail "$what: half a pair left (status $s)"
    elif [[ $s -lt 128 ]]; then fail "$what: nothing written but status $s"
    else passes=$((passes + 1)); fi
  done
  rm -f sig.off sig.off.wmrec
  s=$(interrupted "$sig" 1 "$tool" attack cluster fine.off sig.off)
  test -z "$(find . -name '.cgal_wm-*')" || fail "attack interrupted by SIG$sig: temporary files left behind (status $s)"
done
rm -f fine.off sig.off sig.off.wmrec

if "$tool" --version | grep -q '^cgal_wm [0-9]'; then passes=$((passes + 1)); else fail "--version"; fi
if "$tool" detect --help | grep -q '(=1e-06)'; then passes=$((passes + 1)); else fail "--max-pfa default shown as 1e-06"; fi
test "$sums" = "$(cksum original.off marked.off marked.off.wmrec)" || fail "inputs modified"
test -z "$(find . -name '.cgal_wm-*')" || fail "temporary files left behind"

echo "bad input: $passes passed, $failures failed"
test "$failures" -eq 0
