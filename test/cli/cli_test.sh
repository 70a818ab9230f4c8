#!/usr/bin/env bash
# Contract tests of the cgal_wm command: exit statuses, refusal to overwrite, one-line errors,
# JSON keys, atomic outputs. Usage: cli_test.sh PATH_TO_CGAL_WM MODEL
set -u
tool="$1"
model="$2"
# shellcheck source=test/cli/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"

cp "$model" "$work/original.off"
orig_sum="$(cksum <"$work/original.off")"

# embed, then detect with the right and the wrong key
s=$(status_of "$tool" embed "$work/original.off" "$work/marked.off" --key k1 --json --quiet)
check "embed exits 0" test "$s" -eq 0
for k in bits requested_bits marked_vertices coarse_vertices threshold rms max seconds; do
  check "embed --json has \"$k\"" grep -q "\"$k\":" "$work/out"
done
check "record written next to the output" test -s "$work/marked.off.wmrec"
check "record starts with its format line" grep -q '^cgal_wm-record 2$' "$work/marked.off.wmrec"
check "record carries a MAC" grep -q '^mac [0-9a-f]\{64\}$' "$work/marked.off.wmrec"
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "detect exits 0 when detected" test "$s" -eq 0
for k in correlation bits erased p_value threshold detected message seconds; do
  check "detect --json has \"$k\"" grep -q "\"$k\":" "$work/out"
done
check "detected is true" grep -q '"detected":true' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/original.off" --key k1 --record "$work/marked.off.wmrec")
check "detect exits 1 when not detected (the unmarked original)" test "$s" -eq 1
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key wrong --record "$work/marked.off.wmrec")
check "a wrong key is refused by the record's MAC" test "$s" -eq 3
check "a wrong key: one line saying why" grep -q "MAC does not match" "$work/err"

# a surface-RMS budget: met on both one-sided distances, said in the JSON, and detected
s=$(status_of "$tool" embed "$work/original.off" "$work/budget.off" --key k1 --surface-rms 1e-4 --json --quiet)
check "embed --surface-rms exits 0" test "$s" -eq 0
check "embed --surface-rms meets the budget both ways" python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
a, b = j["surface_rms_original_to_marked"], j["surface_rms_marked_to_original"]
sys.exit(0 if j["surface_rms_budget"] == 1e-4 and 0.9e-4 <= max(a, b) <= 1e-4 and 1 <= j["embedding_rounds"] <= 6 else 1)' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/budget.off" --key k1 --record "$work/budget.off.wmrec")
check "the copy made at a surface-RMS budget is detected" test "$s" -eq 0

# a message round trip
s=$(status_of "$tool" embed "$work/original.off" "$work/msg.off" --key k2 --message "(c) ACME" --threshold 0.02 --record "$work/msg.rec")
check "embed --message exits 0" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/msg.off" --key k2 --record "$work/msg.rec" --json)
check "message detected" test "$s" -eq 0
check "message read back" grep -q '"message":"(c) ACME"' "$work/out"
# a text longer than T = 0.03 allows on this model: the threshold is lowered, and said
long_text="(c) 2026 ACME Models, ltd."
s=$(status_of "$tool" embed "$work/original.off" "$work/long.off" --key k2 --message "$long_text" --json --quiet)
check "a long message is embedded" test "$s" -eq 0
check "at a threshold below 0.03" python3 -c 'import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))["threshold"] < 0.03 else 1)' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/long.off" --key k2 --record "$work/long.off.wmrec" --json)
check "the long message is read back" grep -qF "\"message\":\"$long_text\"" "$work/out"
s=$(status_of "$tool" embed "$work/original.off" "$work/toolong.off" --key k2 --message "$(printf 'x%.0s' {1..200})")
check "a message no level can carry is refused" test "$s" -eq 3
check "saying how much fits" grep -q "at most [0-9]* bytes" "$work/err"
check "and writing nothing" test ! -e "$work/toolong.off"

# --pyramid: the first run builds the original's pyramid and saves it, the next reads it and
# decides the same; a damaged or foreign file is an error and stays as it was
d=(detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/marked.off.wmrec" --json)
s=$(status_of "$tool" "${d[@]}" --pyramid "$work/head.pyramid")
check "detect --pyramid builds and detects" test "$s" -eq 0
check "the pyramid file is written" test -s "$work/head.pyramid"
check "JSON says it was built" grep -q '"pyramid_read":false' "$work/out"
strip() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); [j.pop(k) for k in ("seconds","stage_seconds","pyramid_read")]; print(json.dumps(j, sort_keys=True))' "$1"; }
built_json=$(strip "$work/out")
pyr_sum=$(cksum <"$work/head.pyramid")
s=$(status_of "$tool" "${d[@]}" --pyramid "$work/head.pyramid")
check "detect --pyramid reads it and detects" test "$s" -eq 0
check "JSON says it was read" grep -q '"pyramid_read":true' "$work/out"
check "the same decision, bit for bit" test "$(strip "$work/out")" = "$built_json"
check "the pyramid file is left as it was" test "$(cksum <"$work/head.pyramid")" = "$pyr_sum"
cp "$work/head.pyramid" "$work/damaged.pyramid"
printf 'x' | dd of="$work/damaged.pyramid" bs=1 seek=5000 conv=notrunc status=none
damaged_sum=$(cksum <"$work/damaged.pyramid")
s=$(status_of "$tool" "${d[@]}" --pyramid "$work/damaged.pyramid")
check "a damaged pyramid file is an error" test "$s" -eq 3
check "saying its digest does not match" grep -q "digest does not match" "$work/err"
check "and it is not overwritten" test "$(cksum <"$work/damaged.pyramid")" = "$damaged_sum"
s=$(status_of "$tool" "${d[@]}" --pyramid "$work/original.off")
check "a mesh given as the pyramid file is an error" test "$s" -eq 3
check "the original is untouched" test "$(cksum <"$work/original.off")" = "$orig_sum"
s=$(status_of "$tool" detect "$work/original.off" "$work/long.off" --key k2 --record "$work/long.off.wmrec" --pyramid "$work/head.pyramid" --json)
check "the saved pyramid serves another record of the same original" test "$s" -eq 0
check "read, not rebuilt" grep -q '"pyramid_read":true' "$work/out"
python3 -c 'import sys
lines = open(sys.argv[1]).read().split("\n")
out, nv = [], None
for i, l in enumerate(lines):
    f = l.split()
    if nv is None and len(f) == 3 and i > 0 and f[0].isdigit(): nv = int(f[0]); out.append(l); start = i + 1; continue
    if nv is not None and start <= i < start + nv: out.append(" ".join(str(2 * float(x)) for x in f)); continue
    out.append(l)
open(sys.argv[2], "w").write("\n".join(out))' "$work/original.off" "$work/twice.off"
s=$(status_of "$tool" embed "$work/twice.off" "$work/twice-marked.off" --key k1 --quiet)
check "a second original is embedded" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/twice.off" "$work/twice-marked.off" --key k1 --record "$work/twice-marked.off.wmrec" --pyramid "$work/head.pyramid")
check "the pyramid of another original is refused" test "$s" -eq 3
check "saying so" grep -q "not built from this original" "$work/err"
s=$(status_of "$tool" "${d[@]}" --pyramid "$work")
check "a directory as the pyramid file is an error" test "$s" -eq 3
s=$(status_of "$tool" "${d[@]}" --pyramid "$work/no-such-dir/head.pyramid")
check "an unwritable pyramid path fails before the work" test "$s" -eq 3
s=$(status_of "$tool" embed "$work/original.off" "$work/shop.off" --key k3 --pyramid "$work/shop.pyramid" --json --quiet)
check "embed --pyramid saves the pyramid with the outputs" test "$s" -eq 0 -a -s "$work/shop.pyramid"
check "embed JSON names it" grep -q '"pyramid_file":"[^"]*shop.pyramid"' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/shop.off" --key k3 --record "$work/shop.off.wmrec" --pyramid "$work/shop.pyramid" --json)
check "and detection reads it" test "$s" -eq 0
check "read, not built" grep -q '"pyramid_read":true' "$work/out"
shop_sum=$(cksum <"$work/shop.pyramid")
s=$(status_of "$tool" embed "$work/original.off" "$work/shop-again.off" --key k3 --pyramid "$work/shop.pyramid" --json --quiet)
check "embed --pyramid reads an existing file" test "$s" -eq 0
check "embed JSON says it was read" grep -q '"pyramid_read":true' "$work/out"
check "the same marked copy, bit for bit" cmp -s "$work/shop.off" "$work/shop-again.off"
check "the pyramid file is not rewritten" test "$(cksum <"$work/shop.pyramid")" = "$shop_sum"
s=$(status_of "$tool" embed "$work/original.off" "$work/shop-coarse.off" --key k3 --coarse 100 --pyramid "$work/shop.pyramid")
check "a pyramid built for other options is refused by embed" test "$s" -eq 3
check "saying which level it reaches" grep -q "reaches level" "$work/err"
check "and nothing is written" test ! -e "$work/shop-coarse.off"
s=$(status_of "$tool" embed "$work/original.off" "$work/shop2.off" --key k3 --pyramid "$work/original.off")
check "embed refuses a pyramid path that is the original" test "$s" -eq 2
check "the original is untouched" test "$(cksum <"$work/original.off")" = "$orig_sum"
check "and writes nothing" test ! -e "$work/shop2.off"

# refusals and errors: status >= 2, exactly one line on stderr, inputs untouched
s=$(status_of "$tool" embed "$work/original.off" "$work/original.off" --key k1)
check "OUTPUT == ORIGINAL refused" test "$s" -ge 2
check "one error line" test "$(wc -l <"$work/err")" -eq 1
check "original untouched" test "$(cksum <"$work/original.off")" = "$orig_sum"
s=$(status_of "$tool" embed "$work/missing.off" "$work/x.off" --key k1)
check "missing input is an error" test "$s" -ge 2
check "missing input: one error line" test "$(wc -l <"$work/err")" -eq 1
check "no output after a failed embed" test ! -e "$work/x.off"
s=$(status_of "$tool" embed "$work/original.off" "$work/y.off")
check "missing --key is an error" test "$s" -ge 2
s=$(status_of "$tool" embed "$work/original.off" "$work/y.off" --key k --bits 10 --message hi)
check "--bits with --message is an error" test "$s" -ge 2
printf 'garbage\n' >"$work/bad.wmrec"
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/bad.wmrec")
check "malformed record is an error" test "$s" -ge 2
check "malformed record: one error line" test "$(wc -l <"$work/err")" -eq 1
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/marked.off.wmrec" --max-pfa 2)
check "bad --max-pfa is an error" test "$s" -ge 2
# a suspect with another connectivity (a different model) is reported, not crashed on
printf 'OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' >"$work/tet.off"
s=$(status_of "$tool" detect "$work/original.off" "$work/tet.off" --key k1 --record "$work/marked.off.wmrec" --no-resampling)
check "other connectivity without resampling is an error" test "$s" -ge 2
check "other connectivity says why" grep -q "connectivity" "$work/err"
s=$(status_of "$tool" detect "$work/original.off" "$work/tet.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "another model is registered, resampled and not detected" test "$s" -eq 1
check "detect --json reports resampling" grep -q '"resampled":true' "$work/out"

# help for every verb, info and attack
for v in embed detect info attack; do
  s=$(status_of "$tool" "$v" --help)
  check "$v --help exits 0" test "$s" -eq 0
done
s=$(status_of "$tool" info "$work/original.off" --json)
check "info exits 0" test "$s" -eq 0
check "info --json has vertices" grep -q '"vertices":' "$work/out"
s=$(status_of "$tool" attack noise "$work/marked.off" "$work/attacked.off" --amplitude 0.001)
check "attack exits 0" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/attacked.off" --key k1 --record "$work/marked.off.wmrec")
check "mildly attacked copy detected" test "$s" -eq 0
s=$(status_of "$tool" attack simplify "$work/marked.off" "$work/half.off" --keep 0.5)
check "attack simplify exits 0" test "$s" -eq 0
s=$(status_of "$tool" attack reorder "$work/half.off" "$work/shuffled.off" --seed 3)
check "attack reorder exits 0" test "$s" -eq 0
s=$(status_of "$tool" attack similarity "$work/shuffled.off" "$work/moved.off" --seed 3 --json)
check "attack similarity exits 0" test "$s" -eq 0
check "attack --json reports the vertices left" grep -q '"vertices":' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/moved.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "decimated, shuffled and moved copy detected" test "$s" -eq 0
check "detect --json reports registration" grep -q '"registered":true' "$work/out"
# threads change the time, not one digit of the result
sed -E 's/"stage_seconds":\{[^}]*\}//; s/"seconds":[^,}]*//g' "$work/out" >"$work/serial.json"
s=$(status_of "$tool" detect "$work/original.off" "$work/moved.off" --key k1 --record "$work/marked.off.wmrec" --json --jobs 3)
check "detect --jobs 3 detects" test "$s" -eq 0
sed -E 's/"stage_seconds":\{[^}]*\}//; s/"seconds":[^,}]*//g' "$work/out" >"$work/threaded.json"
check "detect --jobs 3 prints the serial result" cmp -s "$work/serial.json" "$work/threaded.json"
s=$(status_of "$tool" detect "$work/original.off" "$work/moved.off" --key k1 --record "$work/marked.off.wmrec" --jobs 0)
check "detect --jobs 0 is a usage error" test "$s" -eq 2
s=$(status_of "$tool" attack crop "$work/marked.off" "$work/cropped.off" --side y+)
check "attack crop exits 0" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/cropped.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "cropped copy detected" test "$s" -eq 0
# several suspects: one pyramid build, one result each, exit 0 only when all are detected
s=$(status_of "$tool" detect "$work/original.off" "$work/moved.off" "$work/cropped.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "batch detect of two marked copies exits 0" test "$s" -eq 0
check "batch detect counts the suspects" grep -q '"suspects":2' "$work/out"
check "batch detect counts the detected" grep -q '"suspects_detected":2' "$work/out"
check "batch detect names each suspect" grep -q "\"suspect\":\"$work/cropped.off\"" "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/moved.off" "$work/original.off" --key k1 --record "$work/marked.off.wmrec")
check "batch detect with an unmarked suspect exits 1" test "$s" -eq 1
check "batch detect prints a result line a suspect" test "$(grep -c '^/.*: \(DETECTED\|not detected\):' "$work/out")" -eq 2
check "batch detect prints the count" grep -q '^1 of 2 suspects detected$' "$work/out"
s=$(status_of "$tool" detect "$work/original.off" "$work/missing.off" "$work/moved.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "batch detect with an unreadable suspect exits 3" test "$s" -eq 3
check "batch detect reports the unreadable suspect" grep -q '"error":"cgal_wm: cannot read' "$work/out"
check "batch detect still tests the others" grep -q '"suspects_detected":1' "$work/out"
for bad in "crop --side w+" "simplify --keep 0" "simplify --keep 1.5" "laplacian --lambda 2" "crop --fraction 1 --side x-"; do
  # shellcheck disable=SC2086
  s=$(status_of "$tool" attack ${bad%% *} "$work/marked.off" "$work/bad.off" ${bad#* })
  check "attack $bad is an error" test "$s" -ge 2
  check "attack $bad writes nothing" test ! -e "$work/bad.off"
done
# the informed detector and the union of both tests, selectable
s=$(status_of "$tool" attack laplacian "$work/marked.off" "$work/smoothed.off" --lambda 0.5 --iterations 15)
check "attack laplacian exits 0" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/smoothed.off" --key k1 --record "$work/marked.off.wmrec" --statistic combined --json)
check "detect --statistic combined decides (exit 0 or 1)" test "$s" -le 1
for k in statistic sign_p_value informed_p_value informed_z informed_filter; do
  check "detect --statistic combined --json has \"$k\"" grep -q "\"$k\":" "$work/out"
done
check "the combined statistic is reported" grep -q '"statistic":"combined"' "$work/out"
cp "$work/out" "$work/smoothed.json"
s=$(status_of "$tool" detect "$work/original.off" "$work/original.off" --key k1 --record "$work/marked.off.wmrec" --statistic informed)
check "the informed detector does not detect the unmarked original" test "$s" -eq 1
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/marked.off.wmrec" --statistic median)
check "an unknown statistic is a usage error" test "$s" -eq 2
s=$(status_of "$tool" detect "$work/original.off" "$work/smoothed.off" --key k1 --record "$work/marked.off.wmrec" --weights decorrelating --json)
check "detect --weights decorrelating decides (exit 0 or 1)" test "$s" -le 1
check "the weights are reported" grep -q '"informed_weights":"decorrelating"' "$work/out"
check "the default weights are the adaptive ones" grep -q '"informed_weights":"adaptive"' "$work/smoothed.json"
s=$(status_of "$tool" detect "$work/original.off" "$work/marked.off" --key k1 --record "$work/marked.off.wmrec" --weights equal)
check "unknown weights are a usage error" test "$s" -eq 2
# a non-manifold suspect (vertex clustering leaves a soup) is read, repaired and decided
s=$(status_of "$tool" attack cluster "$work/marked.off" "$work/clustered.off" --cell 0.01)
check "attack cluster exits 0" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/clustered.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "a clustered (soup) suspect is decided, not refused" test "$s" -le 1
check "its repair is reported" grep -q '"suspect_repairs":"read as a polygon soup' "$work/out"
check "a resampled suspect gets the surface reading's p-value" grep -q '"surface_p_value":[0-9]' "$work/out"
check "and its z" grep -q '"surface_z":-\?[0-9]' "$work/out"
check "a same-connectivity suspect has none" sh -c "! grep -q '\"surface_p_value\":[0-9]' '$work/smoothed.json'"
# a point cloud (the marked copy's vertices, no faces) is read as a point set and detected
awk 'NR == 2 { n = $1; print n, 0, 0; next } NR == 1 || NR <= n + 2' "$work/marked.off" > "$work/cloud.off"
s=$(status_of "$tool" detect "$work/original.off" "$work/cloud.off" --key k1 --record "$work/marked.off.wmrec" --json)
check "a point-cloud suspect is detected" test "$s" -eq 0
check "it is reported as a point set" grep -q '"suspect_point_set":true' "$work/out"
check "its reading is reported" grep -q '"suspect_repairs":"read as a point set of' "$work/out"
check "a mesh suspect is not a point set" grep -q '"suspect_point_set":false' "$work/smoothed.json"
awk 'NR > 2 && NR <= n + 2 { print $1, $2, $3 } NR == 2 { n = $1 }' "$work/marked.off" > "$work/cloud.xyz"
s=$(status_of "$tool" detect "$work/original.off" "$work/cloud.xyz" --key k1 --record "$work/marked.off.wmrec")
check "an XYZ point cloud is detected" test "$s" -eq 0
s=$(status_of "$tool" detect "$work/original.off" "$work/cloud.off" --key k1 --record "$work/marked.off.wmrec" --no-resampling)
check "a point set without resampling is refused (exit 3)" test "$s" -eq 3
s=$(status_of "$tool" frobnicate)
check "unknown verb is an error" test "$s" -ge 2
check "no temporary files left behind" test -z "$(find "$work" -name '.cgal_wm-*')"

# every class of bad input, through the command (see bad_input.sh)
bash "$(dirname "${BASH_SOURCE[0]}")/bad_input.sh" "$tool" "$work" || failures=$((failures + 1))

echo "cli: $passes passed, $failures failed"
test "$failures" -eq 0
