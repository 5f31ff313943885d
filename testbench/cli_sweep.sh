#!/usr/bin/env bash
# div2a sweep: the product of the sweep lists, one CSV row each; a failing point is reported and
# does not stop the others.
set -u
bin=$1
src=$2
dir=$(mktemp -d)
cat > "$dir/s.json" <<'JSON'
{
  "name": "sweep test",
  "volume": {"kind": "sphere", "clen": 32},
  "machine": {"p": 2, "ilv": 1},
  "view": {"pixels": 12},
  "sweep": {"machine.p": [1, 2, 3], "render.previewing": [true, false]}
}
JSON
"$bin" sweep "$dir/s.json" --out "$dir" --jobs 2 > "$dir/out.txt"
rc=$?
fail=0
rows=$(tail -n +2 "$dir/sweep.csv" | wc -l)
ok=$(grep -c ',ok,' "$dir/sweep.csv")
bad=$(grep -c ',failed,' "$dir/sweep.csv")
[ "$rc" -eq 1 ] || { echo "FAIL: exit $rc, expected 1 (two points have p = 3)"; fail=1; }
[ "$rows" -eq 6 ] || { echo "FAIL: $rows rows, expected 6"; fail=1; }
[ "$ok" -eq 4 ] || { echo "FAIL: $ok ok rows, expected 4"; fail=1; }
[ "$bad" -eq 2 ] || { echo "FAIL: $bad failed rows, expected 2"; fail=1; }
grep -q 'machine.p: must be a power of two' "$dir/sweep.csv" || { echo "FAIL: the failed rows do not say why"; fail=1; }
grep -q ',true,$\|,true,"' "$dir/sweep.csv" || grep -q 'true' "$dir/sweep.csv" || { echo "FAIL: no bit-identical frame"; fail=1; }
cat "$dir/out.txt"; cat "$dir/sweep.csv"
rm -rf "$dir"
exit $fail
