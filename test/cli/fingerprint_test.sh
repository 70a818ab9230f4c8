#!/usr/bin/env bash
# Contract tests of `cgal_wm fingerprint`: one copy and record per key, named from a digest of
# the key (the key is written nowhere), the JSON summary, shards that split the keys without
# overlap, resumption (finished copies are skipped, a damaged one is redone), the same copies
# with one thread or several, and usage errors (exit 2, one line on stderr, nothing written).
# Usage: fingerprint_test.sh PATH_TO_CGAL_WM MODEL
set -u
tool="$1"
model="$2"
# shellcheck source=test/cli/harness.sh
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
printf 'first buyer\nsecond buyer\nthird buyer\nfourth buyer\n' >"$work/keys"
mkdir "$work/serial" "$work/parallel" "$work/shards" "$work/bad"

s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/serial" --jobs 1)
check "fingerprint exits 0" test "$s" -eq 0
cp "$work/out" "$work/serial.json"
check "four copies written" grep -q '"written":4' "$work/serial.json"
check "none failed" grep -q '"failed":0' "$work/serial.json"
check "four meshes" test "$(find "$work/serial" -name 'copy-*.off' | wc -l)" -eq 4
check "four records" test "$(find "$work/serial" -name 'copy-*.off.wmrec' | wc -l)" -eq 4
check "no temporary file left" test -z "$(find "$work/serial" -name '.cgal_wm-*')"
check "progress on stderr" grep -q 'fingerprint: 4 of 4 copies' "$work/err"
check "every copy carries its bits unattacked" test "$(grep -o '"unattacked_correlation":1.0' "$work/serial.json" | wc -l)" -eq 4
check "no key in any file name or file" test -z "$(grep -rl 'buyer' "$work/serial"; find "$work/serial" -name '*buyer*')"
check "no key in the summary" test -z "$(grep -o 'buyer' "$work/serial.json")"

# each copy is detected with its own key and record, and not with another buyer's
name_of() { printf 'cgal_wm fingerprint copy name\0%s' "$1" | sha256sum | cut -c1-24 | sed 's/^/copy-/'; }
first="$work/serial/$(name_of 'first buyer').off"
check "the copy of a key is named from its digest" test -s "$first"
s=$(status_of "$tool" detect "$model" "$first" --key 'first buyer' --record "$first.wmrec")
check "the first buyer's copy is detected with the first key" test "$s" -eq 0
second="$work/serial/$(name_of 'second buyer').off"
s=$(status_of "$tool" detect "$model" "$first" --key 'second buyer' --record "$second.wmrec")
check "another buyer's record and key do not detect it" test "$s" -ne 0

# several threads write the same bytes
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/parallel" --jobs 3 --quiet)
check "fingerprint --jobs 3 exits 0" test "$s" -eq 0
check "--quiet prints no progress" test ! -s "$work/err"
check "three threads give the serial copies" diff -r "$work/serial" "$work/parallel"

# shards: 0/2 and 1/2 together are the whole run
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --shard 0/2 --quiet --pyramid "$work/model.pyramid")
check "shard 0/2 exits 0" test "$s" -eq 0
check "shard 0/2 saves the pyramid" test -s "$work/model.pyramid"
check "and says it built it" grep -q '"pyramid_read":false' "$work/out"
check "shard 0/2 writes two copies" grep -q '"written":2' "$work/out"
check "shard 0/2 takes the keys of even index" grep -q '"index":2' "$work/out"
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --shard 1/2 --quiet --pyramid "$work/model.pyramid")
check "shard 1/2 writes the other two" grep -q '"written":2' "$work/out"
check "from the saved pyramid" grep -q '"pyramid_read":true' "$work/out"
check "the shards together are the serial run" diff -r "$work/serial" "$work/shards"

# resumption: a finished run skips everything and builds no pyramid; a damaged record is redone
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --quiet)
check "a finished run exits 0" test "$s" -eq 0
check "a finished run skips every copy" grep -q '"skipped":4' "$work/out"
check "a finished run writes nothing" grep -q '"written":0' "$work/out"
check "a finished run builds no pyramid" grep -q '"pyramid_seconds":0.0' "$work/out"
sed -i 's/^bits .*/bits 1/' "$work/shards/$(name_of 'third buyer').off.wmrec"
rm "$work/shards/$(name_of 'fourth buyer').off"
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --quiet)
check "a resumed run exits 0" test "$s" -eq 0
check "the altered and the missing copy are redone" grep -q '"written":2' "$work/out"
check "the others are skipped" grep -q '"skipped":2' "$work/out"
check "the resumed copies are the serial ones" diff -r "$work/serial" "$work/shards"

# the directory keeps the options and original its copies were made for: a run with another
# budget or of another original is refused before it writes anything
check "the directory's manifest is written" test -s "$work/serial/fingerprint.json"
check "the manifest names the options" grep -q '"target_surface_rms": 0.0' "$work/serial/fingerprint.json"
before="$(ls -l --time-style=+%s.%N "$work/serial" | md5sum)"
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/serial" --surface-rms 1e-4 --quiet)
check "another budget in the same directory is a usage error" test "$s" -eq 2
check "it says why, in one line" grep -q "with other options" "$work/err"
check "  (one line)" test "$(wc -l <"$work/err")" -eq 1
# the model with its first vertex (line 3 of the OFF file) moved a little
awk 'NR == 3 { $1 = $1 + 0.01 } { print }' "$model" >"$work/other.off"
s=$(status_of "$tool" fingerprint "$work/other.off" --keys "$work/keys" --out-dir "$work/serial" --quiet)
check "another original in the same directory is a usage error" test "$s" -eq 2
check "the refused runs changed nothing" test "$before" = "$(ls -l --time-style=+%s.%N "$work/serial" | md5sum)"
printf 'not json' >"$work/shards/fingerprint.json.bad"
cp "$work/shards/fingerprint.json" "$work/manifest.saved"
cp "$work/shards/fingerprint.json.bad" "$work/shards/fingerprint.json"
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --quiet)
check "an unreadable manifest is a usage error" test "$s" -eq 2
mv "$work/manifest.saved" "$work/shards/fingerprint.json"
rm "$work/shards/fingerprint.json.bad"
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/shards" --quiet)
check "the same options resume as before" grep -q '"skipped":4' "$work/out"

# usage errors: exit 2, one line on stderr, nothing written
printf 'a\n\nb\n' >"$work/empty-line"
printf 'a\nb\na\n' >"$work/repeated"
for bad in "--keys $work/keys" "--out-dir $work/bad" "--keys $work/keys --out-dir $work/bad --jobs 0" \
           "--keys $work/keys --out-dir $work/bad --shard 2/2" "--keys $work/keys --out-dir $work/bad --shard 1" \
           "--keys $work/keys --out-dir $work/bad --bits x" "--keys $work/keys --out-dir $work/bad --frob" \
           "--keys $work/keys --out-dir $work/bad --strength 0.1 --rms 0.001" \
           "--keys $work/keys --out-dir $work/bad --rms 0.001 --surface-rms 0.001" \
           "--keys $work/keys --out-dir $work/bad --surface-rms 0" \
           "--keys $work/keys --out-dir $work/bad --jobs 2 --jobs 3"; do
  # shellcheck disable=SC2086
  s=$(status_of "$tool" fingerprint "$model" $bad)
  check "fingerprint $bad is a usage error" test "$s" -eq 2
  check "fingerprint $bad says so in one line" test "$(wc -l <"$work/err")" -eq 1
done
for bad in "$work/empty-line" "$work/repeated" "$work/no-such-file"; do
  s=$(status_of "$tool" fingerprint "$model" --keys "$bad" --out-dir "$work/bad")
  check "key file $(basename "$bad") is refused" test "$s" -eq 3
  check "key file $(basename "$bad"): one line on stderr" test "$(wc -l <"$work/err")" -eq 1
done
s=$(status_of "$tool" fingerprint "$model" --keys "$work/keys" --out-dir "$work/no-such-dir")
check "a missing output directory is refused" test "$s" -eq 3
check "nothing written on errors" test -z "$(ls -A "$work/bad")"

echo "fingerprint CLI: $passes passed, $failures failed"
test "$failures" -eq 0
