#!/usr/bin/env bash
# Benchmarks (never part of the test run): prints tables and writes results/perf/*.csv.
#   golden_throughput.csv  the golden voxel processor alone
#   vp_throughput.csv      the SystemC voxel processor alone, tracing off and on
#   frame.csv              the paper's frame: machine against golden, peak memory against its budget
#   scaling.csv            wall time, memory and work against p, clen and image size (one child per point)
#   sweep_throughput.csv   div2a sweep: scenarios per minute with 1 and 2 jobs
#   tracing_cost.csv       tracing off against a build without tracing (build-notrace)
# DIV2A_BENCH_QUICK=1 makes the scaling benchmark smaller; DIV2A_BENCH_PAIRS (default 3) is the
# number of alternating runs of the two builds in the tracing comparison.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
notrace=${DIV2A_NOTRACE_BUILD_DIR:-$root/build-notrace}
perf=$root/results/perf
pairs=${DIV2A_BENCH_PAIRS:-3}
"$root/scripts/build.sh" >&2
# The same build type as build.sh's (RelWithDebInfo: -O2 -g -DNDEBUG), so that the two builds
# differ in the tracing test only; the tests need tracing and are left out.
cmake -S "$root" -B "$notrace" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDIV2A_NO_TRACING=ON -DDIV2A_BUILD_TESTS=OFF >/dev/null
cmake --build "$notrace" -j "$(nproc)" --target bench_vp_throughput >&2
mkdir -p "$perf"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the start (other work on the cores shows in the wall times)"
echo; echo "== golden voxel processor"
"$build/bench_golden_throughput" "$perf/golden_throughput.csv"

echo; echo "== SystemC voxel processor alone"
"$build/bench_vp_throughput" "$perf/vp_throughput.csv"

echo; echo "== the paper's frame"
"$build/bench_frame" "$perf/frame.csv"

echo; echo "== scaling"
"$build/bench_scaling" "$perf/scaling.csv"

echo; echo "== div2a sweep: scenarios per minute"
echo "jobs,runs,failed,seconds,runs_per_minute" > "$perf/sweep_throughput.csv"
printf '%5s %5s %7s %9s %9s\n' jobs runs failed seconds runs/min
for jobs in 1 2; do
  out=$tmp/sweep$jobs
  mkdir -p "$out"
  t0=$(date +%s.%N)
  "$build/div2a" sweep "$root/bench/sweep_throughput.json" --out "$out" --jobs "$jobs" >/dev/null 2>&1 || true
  t1=$(date +%s.%N)
  runs=$(($(wc -l < "$out/sweep.csv") - 1))
  failed=$(grep -c ',failed,' "$out/sweep.csv" || true)
  awk -v j="$jobs" -v r="$runs" -v f="$failed" -v a="$t0" -v b="$t1" 'BEGIN {
    s = b - a; printf "%5d %5d %7d %9.2f %9.1f\n", j, r, f, s, r / s * 60 }'
  awk -v j="$jobs" -v r="$runs" -v f="$failed" -v a="$t0" -v b="$t1" 'BEGIN {
    s = b - a; printf "%d,%d,%d,%.3f,%.2f\n", j, r, f, s, r / s * 60 }' >> "$perf/sweep_throughput.csv"
done

echo; echo "== tracing off against a build without tracing (bench_vp_throughput, $pairs alternating pairs, best of 5 each)"
# Alternating, so that a change in the machine's load hits both builds alike.
for i in $(seq 1 "$pairs"); do
  "$build/bench_vp_throughput" "$tmp/trace$i.csv" --off-only >/dev/null
  "$notrace/bench_vp_throughput" "$tmp/notrace$i.csv" --off-only >/dev/null
done
# Per stream, build and clock (wall, CPU): the best cycles/s over all runs, and the noise: the
# spread of the runs' own bests ((fastest - slowest) / slowest). Columns 9 and 13 of the CSV.
cat "$tmp"/trace*.csv "$tmp"/notrace*.csv | awk -F, -v out="$perf/tracing_cost.csv" '
  $1 == "stream" { next }
  { streams[$1] = 1
    for (c = 0; c < 2; ++c) {
      k = $1 SUBSEP $2 SUBSEP c; v = (c == 0 ? $9 : $13) + 0
      if (!(k in best) || v > best[k]) best[k] = v
      if (!(k in worst) || v < worst[k]) worst[k] = v
    } }
  END {
    print "stream,clock,tracing_build_cycles_per_second,no_tracing_build_cycles_per_second,difference,noise_tracing_build,noise_no_tracing_build,verdict" > out
    printf "%-18s %5s %15s %17s %11s %8s %8s  %s\n", "stream", "clock", "tracing build", "no-tracing build", "difference", "noise", "noise", "verdict"
    for (s in streams) for (c = 0; c < 2; ++c) {
      clock = c == 0 ? "wall" : "cpu"
      a = best[s, "tracing", c]; b = best[s, "no-tracing", c]
      na = (a - worst[s, "tracing", c]) / worst[s, "tracing", c]; nb = (b - worst[s, "no-tracing", c]) / worst[s, "no-tracing", c]
      d = (b - a) / a; n = na > nb ? na : nb
      verdict = (d < 0 ? -d : d) <= n ? "within the noise" : (d > 0 ? "no-tracing build faster" : "tracing build faster")
      printf "%-18s %5s %15.3e %17.3e %+10.1f%% %7.1f%% %7.1f%%  %s\n", s, clock, a, b, 100 * d, 100 * na, 100 * nb, verdict
      printf "%s,%s,%.6e,%.6e,%.4f,%.4f,%.4f,%s\n", s, clock, a, b, d, na, nb, verdict > out
    }
  }'
