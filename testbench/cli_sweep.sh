#!/usr/bin/env bash
# ctest cli.sweep: div2a sweep (docs/scenarios.md, "Sweeps"). The points in the file's key order
# with each value as written (--list), the CSV's parameters column the same --set arguments; a
# point that fails validation or a check is a row with its error and does not stop the others;
# slices of points (--points) gathered (--gather) give the local sweep's CSV byte for byte, a
# point without a status file is a row that says so; a rerun replaces the last sweep's files and
# refuses a directory holding anything else, which survives; what a result knows (each run's record,
# the frozen sweep file): a gather with another sweep file, over a changed run<i>/scenario.json or
# a named pipe is refused, a malformed stats.json is a row naming its key, slices after an edit run
# the frozen copy, two sweeps into one directory at once refuse the second, and a refused sweep
# leaves a finished one byte for byte; --slurm --dry-run prints a script of at most 1000 array
# tasks that runs div2a by its absolute path, and writes nothing.
# Usage: cli_sweep.sh DIV2A_BINARY SOURCE_DIR
set -u
bin=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }

# The keys against the alphabet, values unsorted: the rows follow the file. Point 1 fails its
# conservation check (exit 1, stats.json written), 2 and 3 fail validation (p = 3), 5 too (the
# fault needs a ring).
cat > "$dir/s.json" <<'JSON'
{
  "name": "sweep test",
  "volume": {"kind": "sphere", "clen": 32},
  "machine": {"p": 2, "ilv": 1},
  "view": {"pixels": 12},
  "sweep": {"machine.p": [2, 3, 1],
            "faults": [{}, {"duplicate_message": {"link": 0, "direction": "up", "message": 1}}]}
}
JSON
dup='faults={"duplicate_message":{"link":0,"direction":"up","message":1}}'

# ---- --list: one line per point, in the CSV's order, as --set arguments ----
"$bin" sweep "$dir/s.json" --list > "$dir/list.txt" || bad "--list exited $?"
printf '%s\n' \
  "0	--set 'machine.p=2' --set 'faults={}'" \
  "1	--set 'machine.p=2' --set '$dup'" \
  "2	--set 'machine.p=3' --set 'faults={}'" \
  "3	--set 'machine.p=3' --set '$dup'" \
  "4	--set 'machine.p=1' --set 'faults={}'" \
  "5	--set 'machine.p=1' --set '$dup'" > "$dir/list.want"
cmp -s "$dir/list.txt" "$dir/list.want" || bad "--list printed: $(cat "$dir/list.txt")"

# ---- the local sweep, into a directory it makes ----
"$bin" sweep "$dir/s.json" --out "$dir/local" --jobs 2 > "$dir/out.txt"
rc=$?
csv=$dir/local/sweep.csv
[ "$rc" -eq 1 ] || bad "exit $rc, expected 1 (four points fail)"
[ "$(tail -n +2 "$csv" | wc -l)" -eq 6 ] || bad "$(tail -n +2 "$csv" | wc -l) rows, expected 6"
column() {  # column CSV NAME: the column's values, one line each (Python's csv: quoted commas)
  /usr/bin/python3 -c 'import csv, sys; [print(r[sys.argv[2]]) for r in csv.DictReader(open(sys.argv[1]))]' "$1" "$2"
}
[ "$(column "$csv" status | tr '\n' ' ')" = "ok failed failed failed ok failed " ] ||
  bad "statuses: $(column "$csv" status | tr '\n' ' ')"
grep -q '^1,.*,"div2a: conservation: 80 ray messages sent, 81 received"$' "$csv" || bad "row 1 does not give its failed check"
[ -s "$dir/local/run1/stats.json" ] || bad "the point whose check failed left no run1/stats.json"
[ "$(grep -c ',"div2a: '"$dir"'/s.json: machine.p: must be a power of two from 1 to 128 (got 3)"$' "$csv")" -eq 2 ] ||
  bad "rows 2 and 3 do not give the validation error"
# Each swept key's typed column after status, then the figures, the error column empty.
grep -q '^4,"machine.p=1 faults={}",ok,1,"{}",25.0,.*,true,50.0,1,"polling",0.0,[0-9.]*,[0-9.]*,.*[0-9],$' "$csv" ||
  bad "row 4 is not ok with its figures"
grep -q "run 2 failed: machine.p=3 faults={}" "$dir/out.txt" || bad "the summary does not name the failed run 2"
for i in 0 1 2 3 4 5; do
  [ -f "$dir/local/run$i.status" ] || bad "no run$i.status"
done
[ "$(head -n 1 "$dir/local/run1.status")" = "exit 1" ] || bad "run1.status: $(cat "$dir/local/run1.status")"
# The record: the sweep's identity, the point, its hash of what ran, its labels.
grep -qx 'point 1' "$dir/local/run1.status" && grep -qx 'set machine.p=2' "$dir/local/run1.status" &&
  grep -qx 'sweep fnv1a64:[0-9a-f]\{16\}' "$dir/local/run1.status" && grep -qx 'scenario fnv1a64:[0-9a-f]\{16\}' "$dir/local/run1.status" &&
  grep -qx 'scenario none' "$dir/local/run2.status" || bad "the records: $(cat "$dir/local/run1.status" "$dir/local/run2.status")"
cmp -s "$dir/s.json" "$dir/local/sweep.scenario.json" || bad "the sweep did not freeze its file into sweep.scenario.json"

# The parameters column is the listed --set arguments, joined by a space.
while IFS=$'\t' read -r i args; do
  eval "set -- $args"
  want=""
  while [ $# -gt 0 ]; do [ "$1" = --set ] || bad "--list line $i: '$1' where --set was expected"; want+="${want:+ }$2"; shift 2; done
  got=$(column "$csv" parameters | sed -n "$((i + 1))p")
  [ "$got" = "$want" ] || bad "row $i parameters '$got', the listed --set arguments '$want'"
done < "$dir/list.txt"
# ... and each row's parameters, pasted after --set, run that point.
"$bin" validate "$dir/s.json" --set 'machine.p=1' --set "$dup" > /dev/null 2> "$dir/v.txt"
grep -q "faults.duplicate_message: needs a ring" "$dir/v.txt" || bad "row 5's --set arguments do not give its error: $(cat "$dir/v.txt")"

# ---- slices, then gather: the same bytes ----
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --points 0-1 > /dev/null
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --points 4 > /dev/null
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/sliced" --points 2-3 --jobs 2 > "$dir/slice.txt" || rc=$?
[ "$rc" -eq 1 ] || bad "--points 2-3 (both fail) exited $rc, expected 1"
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --points 5-5 > /dev/null
[ ! -e "$dir/sliced/sweep.csv" ] || bad "--points wrote sweep.csv"
left=$(ls "$dir/sliced" | grep -vE '^(run[0-5](\.log|\.status)?|sweep\.lock|sweep\.scenario\.json)$' || true)
[ -z "$left" ] || bad "--points left more than run<i>, run<i>.log, run<i>.status, the lock and the frozen file: $left"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/sliced" --gather > /dev/null || rc=$?
[ "$rc" -eq 1 ] || bad "--gather exited $rc, expected 1 (four rows failed)"
cmp "$csv" "$dir/sliced/sweep.csv" || bad "the gathered CSV differs from the local sweep's: $(diff "$csv" "$dir/sliced/sweep.csv")"

# A point without a status file (never ran, or killed) is a failed row saying so.
rm "$dir/sliced/run0.status"
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --gather > /dev/null
empty=$(($(head -1 "$csv" | tr -cd , | wc -c) - 4))  # the figure columns' commas, and the error's
grep -Eq '^0,"machine.p=2 faults=\{\}",failed,2,"\{\}",{'"$empty"'}"run 0 did not finish: no run0.status \(it never ran, or was killed\)"$' \
  "$dir/sliced/sweep.csv" || bad "row 0 without run0.status: $(sed -n 2p "$dir/sliced/sweep.csv")"
# A rerun of a slice replaces its own run<i> and nothing else.
echo '{}' > "$dir/sliced/run0/stats.json"
touch -d '2001-01-01' "$dir/sliced/run4.log"
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --points 0 > /dev/null || bad "--points 0 again failed"
grep -q frames_per_second "$dir/sliced/run0/stats.json" || bad "--points 0 again did not replace run0/stats.json"
[ "$(stat -c %Y "$dir/sliced/run4.log")" = "$(date -d 2001-01-01 +%s)" ] || bad "--points 0 touched run4.log"
"$bin" sweep "$dir/s.json" --out "$dir/sliced" --gather > /dev/null
cmp -s "$csv" "$dir/sliced/sweep.csv" || bad "after the rerun of point 0 the gathered CSV differs from the local sweep's"

# ---- a full rerun: the last sweep's files go, anything else is refused and survives ----
mkdir "$dir/local/run17" && echo '{}' > "$dir/local/run17/stats.json" && echo x > "$dir/local/run17.log"
"$bin" sweep "$dir/s.json" --out "$dir/local" --jobs 2 > /dev/null
[ ! -e "$dir/local/run17" ] && [ ! -e "$dir/local/run17.log" ] || bad "a rerun kept run17 of a larger sweep before"
cmp -s "$csv" "$dir/sliced/sweep.csv" || bad "the rerun's CSV differs"
echo mine > "$dir/local/notes.txt"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/local" > "$dir/o.txt" 2> "$dir/e.txt" || rc=$?
[ "$rc" -eq 2 ] || bad "a sweep into a directory holding notes.txt exited $rc, expected 2"
grep -q "holds notes.txt, which is not a file of a sweep" "$dir/e.txt" || bad "the refusal does not name notes.txt: $(cat "$dir/e.txt")"
[ "$(grep -c '' "$dir/e.txt")" -eq 1 ] && [ ! -s "$dir/o.txt" ] || bad "the refusal is not one line on stderr and nothing on stdout"
[ "$(cat "$dir/local/notes.txt")" = mine ] && [ -s "$dir/local/run0/stats.json" ] && [ -f "$dir/local/sweep.csv" ] ||
  bad "the refused sweep removed files"

# ---- what a result knows: runs of another sweep, or of the file before an edit, are refused ----
refused() {  # refused WHAT FRAGMENT -- ARGS: exit 2, one line on stderr holding FRAGMENT, sweep.csv untouched
  local what=$1 frag=$2 rc=0 csvdir
  shift 3
  csvdir=$(printf '%s\n' "$@" | sed -n '/^--out$/{n;p}')
  cp "$csvdir/sweep.csv" "$dir/csv.before" 2> /dev/null || : > "$dir/csv.before"
  timeout 20 "$bin" "$@" > "$dir/o.txt" 2> "$dir/e.txt" || rc=$?
  [ "$rc" -eq 2 ] || bad "$what: exit $rc, expected 2: $(cat "$dir/e.txt")"
  [ "$(grep -c '' "$dir/e.txt")" -eq 1 ] && [ ! -s "$dir/o.txt" ] && grep -qF -- "$frag" "$dir/e.txt" ||
    bad "$what: not one line with '$frag': $(cat "$dir/e.txt" "$dir/o.txt")"
  if [ -s "$dir/csv.before" ]; then cmp -s "$dir/csv.before" "$csvdir/sweep.csv" || bad "$what: sweep.csv changed"; fi
}
# --gather with another sweep file over the runs.
sed 's/"machine.p": \[2, 3, 1\]/"machine.p": [2, 1]/' "$dir/s.json" > "$dir/other.json"
refused "gather with another sweep file" "other.json: is not the sweep file the runs in $dir/local were made from" \
  -- sweep "$dir/other.json" --out "$dir/local" --gather
mv "$dir/local/sweep.scenario.json" "$dir/frozen.json"  # then each run's record refuses it
refused "gather with another sweep file, no frozen copy" "$dir/local/run0.status: run 0 was made by another sweep" \
  -- sweep "$dir/other.json" --out "$dir/local" --gather
mv "$dir/frozen.json" "$dir/local/sweep.scenario.json"
# A run's scenario.json changed after the run.
cp "$dir/local/run0/scenario.json" "$dir/scenario0.json" && echo ' ' >> "$dir/local/run0/scenario.json"
refused "gather over a changed run0/scenario.json" "$dir/local/run0/scenario.json: is not the scenario run 0 ran" \
  -- sweep "$dir/s.json" --out "$dir/local" --gather
cp "$dir/scenario0.json" "$dir/local/run0/scenario.json"
# A named pipe where a run's log is read: refused, not waited on.
mv "$dir/local/run2.log" "$dir/run2.log" && mkfifo "$dir/local/run2.log"
refused "gather over a named pipe" "$dir/local/run2.log: is not a regular file" -- sweep "$dir/s.json" --out "$dir/local" --gather
rm "$dir/local/run2.log" && mv "$dir/run2.log" "$dir/local/run2.log"
# A stats.json that is JSON but not a run's statistics: a failed row naming the key, not a library's text.
cp "$dir/local/run4/stats.json" "$dir/stats4.json" && echo '{"bus": 3}' > "$dir/local/run4/stats.json"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/local" --gather > "$dir/gather4.txt" 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q '^4,.*,"run 4 ended with status 0 but run4/stats.json has no vp_clock_period_ns (not a run.s statistics)"$' \
  "$dir/local/sweep.csv" || bad "a malformed run4/stats.json: exit $rc, row $(sed -n 6p "$dir/local/sweep.csv")"
# The summary points at the file that holds the cause, the stats.json, not the run's log.
grep -q "^  run 4 failed:.* ($dir/local/run4/stats.json has no vp_clock_period_ns (not a run.s statistics))$" "$dir/gather4.txt" ||
  bad "a malformed run4/stats.json: the summary says $(grep 'run 4 failed' "$dir/gather4.txt")"
cp "$dir/stats4.json" "$dir/local/run4/stats.json"
"$bin" sweep "$dir/s.json" --out "$dir/local" --gather > /dev/null 2>&1
cmp -s "$csv" "$dir/local/sweep.csv" || bad "the restored runs do not gather to the sweep's CSV"
# The sweep file edited between slices: the slices run the copy frozen by the first, the gather
# refuses the edited file and gathers the frozen copy with the rows the runs recorded.
cp "$dir/s.json" "$dir/e.json"
"$bin" sweep "$dir/e.json" --out "$dir/edit" --points 4 > /dev/null || bad "--points 4 of e.json failed"
sed -i 's/"machine.p": \[2, 3, 1\]/"machine.p": [2, 3, 4]/' "$dir/e.json"
rc=0; "$bin" sweep "$dir/e.json" --out "$dir/edit" --points 5 > /dev/null 2> "$dir/e5.txt" || rc=$?
[ "$rc" -eq 1 ] && grep -q "^div2a: warning: $dir/e.json has changed since the sweep in $dir/edit began" "$dir/e5.txt" &&
  grep -qx 'set machine.p=1' "$dir/edit/run5.status" || bad "--points 5 after the edit: exit $rc, $(cat "$dir/e5.txt" "$dir/edit/run5.status")"
refused "gather with the edited file" "e.json: is not the sweep file the runs in $dir/edit were made from" \
  -- sweep "$dir/e.json" --out "$dir/edit" --gather
rc=0; "$bin" sweep "$dir/edit/sweep.scenario.json" --out "$dir/edit" --gather > /dev/null || rc=$?
[ "$rc" -eq 1 ] && grep -q '^4,"machine.p=1 faults={}",ok,' "$dir/edit/sweep.csv" || bad "gather of the frozen copy: $(cat "$dir/edit/sweep.csv")"
# Two sweeps into one directory at once: the second is refused while the first holds it, and the
# first's rows carry its own labels and figures.
echo '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 2}, "sweep": {"view.pixels": [64, 63]}}' > "$dir/first.json"
echo '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 2}, "sweep": {"view.pixels": [40, 1]}}' > "$dir/second.json"
"$bin" sweep "$dir/first.json" --out "$dir/twice" --jobs 1 > /dev/null 2>&1 &
first=$!
for _ in $(seq 200); do [ -e "$dir/twice/sweep.scenario.json" ] && break; sleep 0.02; done
refused "a second sweep into a directory in use" "--out: $dir/twice is in use by another div2a sweep" -- sweep "$dir/second.json" --out "$dir/twice"
wait $first || bad "the first sweep failed"
[ "$(column "$dir/twice/sweep.csv" parameters | tr '\n' ' ')" = "view.pixels=64 view.pixels=63 " ] &&
  tr -d ' \n' < "$dir/twice/run0/scenario.json" | grep -q '"pixels":64' ||
  bad "the first sweep's rows or runs are not its own: $(cat "$dir/twice/sweep.csv")"
# A finished sweep survives a refused new one byte for byte (a bad scenario, a nested sweep).
cp -a "$dir/twice" "$dir/twice.before"
echo '{"sweep": {"sweep": [1]}}' > "$dir/nested.json"
refused "a nested sweep into a finished sweep" "sweep.sweep: a sweep cannot sweep its own sweep" -- sweep "$dir/nested.json" --out "$dir/twice"
diff -r "$dir/twice.before" "$dir/twice" > /dev/null || bad "a refused sweep changed the finished sweep in $dir/twice"

# ---- --missing: only the points without a good run go again, the others stay; the CSV completed ----
# run0 never ran (no status, no run0/), 1, 2, 3 and 5 failed: 0-3,5 rerun, run4 untouched.
cp -a "$dir/local" "$dir/miss" && rm -r "$dir/miss/run0" "$dir/miss/run0.status" "$dir/miss/run0.log" "$dir/miss/sweep.csv"
ino4=$(stat -c %i "$dir/miss/run4/stats.json")
(cd "$dir" && "$bin" sweep s.json --out miss --slurm --missing --chunk 2 --dry-run) > "$dir/miss.sbatch" ||
  bad "--slurm --missing --dry-run exited $?"
grep -qx '#SBATCH --array=0-2' "$dir/miss.sbatch" || bad "5 missing points are not 3 tasks of 2: $(grep array "$dir/miss.sbatch")"
for t in 0 1 2; do  # each task's --points: 0-1, 2-3, 5
  got=$(SLURM_ARRAY_TASK_ID=$t bash -c "$(grep '^points=' "$dir/miss.sbatch"); echo \${points[\$SLURM_ARRAY_TASK_ID]}")
  [ "$got" = "$(echo 0-1 2-3 5 | cut -d ' ' -f $((t + 1)))" ] || bad "resubmitted task $t runs points '$got'"
done
[ ! -e "$dir/miss/sweep.csv" ] && [ ! -e "$dir/miss/slurm" ] || bad "--missing --dry-run wrote into the sweep"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/miss" --missing --jobs 2 > "$dir/miss.txt" 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -qx "sweep: 5 points without a good run in $dir/miss: 0-3,5" "$dir/miss.txt" &&
  grep -q "^sweep: points 0-3,5: 5 runs, 4 failed" "$dir/miss.txt" || bad "--missing: exit $rc: $(cat "$dir/miss.txt")"
[ "$(stat -c %i "$dir/miss/run4/stats.json")" = "$ino4" ] || bad "--missing ran point 4 again, which had a good run"
cmp -s "$csv" "$dir/miss/sweep.csv" || bad "--missing did not complete the CSV: $(diff "$csv" "$dir/miss/sweep.csv")"
grep -qxF "  run 1 failed: machine.p=2 $dup (see $dir/miss/run1.log)" "$dir/miss.txt" && grep -q conservation "$dir/miss/run1.log" ||
  bad "the summary does not point at run1.log, which holds the cause: $(cat "$dir/miss.txt")"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/local" --missing --slurm --dry-run > /dev/null || rc=$?
# A point whose Slurm task never ran it: the summary points at the task's output, which exists.
mkdir "$dir/miss/slurm" && printf 'job 4711\nchunk 2\n' > "$dir/miss/slurm/job" && rm "$dir/miss/run4.status"
echo 'slurmstepd: error: *** JOB 4711 CANCELLED DUE TO TIME LIMIT ***' > "$dir/miss/slurm/task2.out"
rc=0; "$bin" sweep "$dir/s.json" --out "$dir/miss" --gather > "$dir/miss2.txt" 2>&1 || rc=$?
grep -qF "  run 4 failed: machine.p=1 faults={} (see $dir/miss/slurm/task2.out)" "$dir/miss2.txt" &&
  grep -q '^4,.*"run 4 did not finish: no run4.status .*; its Slurm task.s output: '"$dir"'/miss/slurm/task2.out"$' "$dir/miss/sweep.csv" ||
  bad "a point its Slurm task never ran: $(cat "$dir/miss2.txt"; grep '^4,' "$dir/miss/sweep.csv")"
grep -q '^sweep: gathered 6 runs, 5 failed' "$dir/miss2.txt" || bad "the gather's count: $(head -n 1 "$dir/miss2.txt")"

# ---- --slurm --dry-run: the script, nothing written; at most 1000 array tasks by default ----
/usr/bin/python3 -c 'import json; print(json.dumps({"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 1}, "sweep":
  {"render.threshold": list(range(1, 51)), "view.pixels": list(range(1, 51))}}))' > "$dir/big.json"
(cd "$dir" && "$bin" sweep big.json --out big --slurm --dry-run --sbatch-option=--time=5) > "$dir/big.sbatch" ||
  bad "--slurm --dry-run exited $?"
[ ! -e "$dir/big" ] || bad "--dry-run made the directory"
grep -qx '#SBATCH --array=0-833' "$dir/big.sbatch" || bad "2500 points are not 834 tasks of 3: $(grep array "$dir/big.sbatch")"
grep -qx '#SBATCH --time=5' "$dir/big.sbatch" || bad "--sbatch-option=--time=5 is not in the script"
grep -qx "#SBATCH --output=$dir/big/slurm/task%a.out" "$dir/big.sbatch" || bad "the task logs are not under DIR/slurm/"
grep -qxF "cd '$dir'" "$dir/big.sbatch" || bad "the script does not cd to the submission's directory"
grep -qxF "exec '$(readlink -f "$bin")' sweep 'big.json' --out 'big' --points \"\$first-\$last\" --jobs \"\$jobs\"" "$dir/big.sbatch" ||
  bad "the script does not run div2a by its absolute path on its points: $(tail -n 1 "$dir/big.sbatch")"
for t in 0 833; do  # the shell part gives each task its points: 0-2 ... 2499-2499
  got=$(SLURM_ARRAY_TASK_ID=$t bash -c "$(sed -n '/^first=/,/^if \[ "\$last"/p' "$dir/big.sbatch"); echo \$first-\$last")
  [ "$got" = "$([ $t = 0 ] && echo 0-2 || echo 2499-2499)" ] || bad "task $t runs points $got"
done

cat "$dir/out.txt" "$csv"
[ $fail -eq 0 ] && echo "PASS"
exit $fail
