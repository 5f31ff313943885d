#!/usr/bin/env bash
# Benchmarks (never part of the test run): prints tables and writes results/perf/*.csv.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
"$root/scripts/build.sh" >&2
mkdir -p "$root/results/perf"
"$build/bench_golden_throughput" "$root/results/perf/golden_throughput.csv"
"$build/bench_vp_throughput" "$root/results/perf/vp_throughput.csv" 2> >(grep -v -E 'SystemC 2|Copyright|RESERVED|^$' >&2)
"$build/bench_frame" "$root/results/perf/frame.csv"
