#!/usr/bin/env bash
# The same scenario gives byte-identical images, statistics, traces and waveforms on every run,
# and the same image and statistics with tracing on and off; an injected fault through a scenario
# gives a diagnosis on stderr and exit status 1 (docs/faults.md).
set -u
bin=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
sc="$src/scenarios/small_test.json"
run() { "$bin" run "$sc" --no-progress --set view.pixels=32 "$@" > /dev/null 2>&1; }
run --out "$dir/a" --set trace.events=true --set trace.vcd=true --set trace.vcd_cycles=1000 || { echo "FAIL: run a"; fail=1; }
run --out "$dir/b" --set trace.events=true --set trace.vcd=true --set trace.vcd_cycles=1000 || { echo "FAIL: run b"; fail=1; }
run --out "$dir/c" || { echo "FAIL: run c"; fail=1; }
for f in frame.exr frame.png stats.json trace.json vp0.vcd vp1.vcd vp2.vcd vp3.vcd; do
  if cmp -s "$dir/a/$f" "$dir/b/$f"; then echo "ok: $f byte-identical on two runs"; else echo "FAIL: $f differs between two runs"; fail=1; fi
done
# A waveform window later in the frame: idle cycles before it are skipped, the file closes after it.
run --out "$dir/d" --set trace.vcd=true --set 'trace.processors=[2]' --set trace.vcd_from_cycle=40000 \
  --set trace.vcd_cycles=500 || { echo "FAIL: run d"; fail=1; }
for f in frame.exr frame.png stats.json; do
  if cmp -s "$dir/a/$f" "$dir/c/$f"; then echo "ok: $f the same with tracing on and off"; else echo "FAIL: $f differs with tracing on and off"; fail=1; fi
  if cmp -s "$dir/d/$f" "$dir/c/$f"; then echo "ok: $f the same with a late waveform window"; else echo "FAIL: $f differs with a late waveform window"; fail=1; fi
done
if [ -s "$dir/d/vp2.vcd" ] && grep -q "^#$((40000 * 25000))" "$dir/d/vp2.vcd" && ! grep -q "^#$((40500 * 25000))\b" "$dir/d/vp2.vcd"; then
  echo "ok: vp2.vcd holds the window's cycles 40000..40499 (from the frame's start) and no later one"
else
  echo "FAIL: vp2.vcd does not hold exactly its window"; fail=1
fi

# A fault through the scenario: diagnosis on stderr, exit 1, results still written for a look.
"$bin" run "$sc" --no-progress --out "$dir/f" --set 'faults.sram_bit_flip={"processor":2,"voxel":[48,41,38],"bit":11}' \
  > "$dir/f.out" 2> "$dir/f.err"
rc=$?
if [ "$rc" -eq 1 ] && grep -q "memory: processor 2, bank 2, address .* (voxel 48,41,38)" "$dir/f.err" && [ -s "$dir/f/stats.json" ]; then
  echo "ok: an SRAM bit flip gives exit 1 and names the word: $(head -1 "$dir/f.err")"
else
  echo "FAIL: SRAM bit flip: rc $rc, stderr: $(cat "$dir/f.err")"; fail=1
fi
"$bin" run "$sc" --no-progress --out "$dir/g" --set 'faults.sram_bit_flip={"processor":0,"voxel":[32,32,32],"bit":11}' \
  --set checks.memory=true > /dev/null 2> "$dir/g.err"
rc=$?
if [ "$rc" -eq 1 ] && grep -q "voxel 32,32,32" "$dir/g.err"; then
  echo "ok: a flip that no ray sees is found by checks.memory"
else
  echo "FAIL: checks.memory: rc $rc, stderr: $(cat "$dir/g.err")"; fail=1
fi
/usr/bin/python3 -c "
import json,sys; s=json.load(open('$dir/g/stats.json'))
assert s['memory_check']['wrong']==1 and len(s['faults_injected'])==1 and s['diagnoses'], s.get('memory_check')
print('ok: stats.json records the fault, the memory check and the diagnosis')" || fail=1
exit $fail
