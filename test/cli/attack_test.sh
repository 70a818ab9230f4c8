#!/usr/bin/env bash
# Contract tests of `cgal_wm attack`: every registered attack runs by name, --list, checked
# parameters (bad values exit >= 2 with one line on stderr and write nothing), determinism
# per seed, soups for non-manifold results. Usage: attack_test.sh PATH_TO_CGAL_WM MODEL
set -u
tool="$1"
model="$2"
# shellcheck source=test/cli/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
cp "$model" "$work/in.off"

s=$(status_of "$tool" attack --list)
check "attack --list exits 0" test "$s" -eq 0
names=$(grep -o '^[a-z0-9-]*' "$work/out")
for n in reorder noise second-mark relax multires similarity combined centroid-noise laplacian quantize subdivide \
         simplify simplify-lt taubin remesh cluster crop crop-ball gaussian-noise convert; do
  check "--list names $n" grep -qx "$n" <<<"$names"
done
check "--list shows defaults" grep -q 'default 0.0045' "$work/out"

for n in $names; do
  s=$(status_of "$tool" attack "$n" "$work/in.off" "$work/$n.off" --json)
  check "attack $n exits 0" test "$s" -eq 0
  check "attack $n writes its output" test -s "$work/$n.off"
done
check "cluster says it wrote a soup" grep -q '"soup":true' <("$tool" attack cluster "$work/in.off" "$work/c2.off" --json)
check "the soup is an OFF file" grep -q '^OFF' "$work/cluster.off"

"$tool" attack noise "$work/in.off" "$work/n1.off" --seed 5 >/dev/null
"$tool" attack noise "$work/in.off" "$work/n2.off" --seed 5 >/dev/null
"$tool" attack noise "$work/in.off" "$work/n3.off" --seed 6 >/dev/null
check "same seed, same copy" cmp -s "$work/n1.off" "$work/n2.off"
check "another seed, another copy" test -n "$(cmp "$work/n1.off" "$work/n3.off" 2>&1)"

for bad in "relax --steps -1" "relax --steps 4e9" "relax --steps 2.5" "noise --amplitude nan" "noise --amplitude inf" \
           "noise --amplitude 0.1x" "noise --amplitude" "noise --seed -3" "noise --seed 1.5" "frobnicate" \
           "noise --frob 1" "noise --amplitude 0.1 --amplitude 0.2" "crop --side w+" "subdivide --scheme cubic" \
           "taubin --mu 0.5" "quantize --bits 0" "convert --format gltf"; do
  rm -f "$work/bad.off"
  # shellcheck disable=SC2086
  s=$(status_of "$tool" attack ${bad%% *} "$work/in.off" "$work/bad.off" ${bad#"${bad%% *}"})
  check "attack $bad is an error" test "$s" -ge 2
  check "attack $bad writes nothing" test ! -e "$work/bad.off"
  check "attack $bad says so in one line" test "$(wc -l <"$work/err")" -eq 1
done
s=$(status_of "$tool" attack noise "$work/in.off" "$work/in.off")
check "attack refuses to overwrite its input" test "$s" -ge 2
check "input untouched" cmp -s "$model" "$work/in.off"
s=$(status_of "$tool" attack noise "$work/missing.off" "$work/x.off")
check "missing input is an error" test "$s" -ge 2
check "no temporary files left behind" test -z "$(find "$work" -name '.*.tmp*')"

echo "attack cli: $passes passed, $failures failed"
test "$failures" -eq 0
