#!/usr/bin/env bash
# Regenerates everything under results/ (see results/README.md): the standard scenarios' frames
# and statistics, and the benchmarks' figures. About 7 minutes on 2 cores (the benchmarks 4).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${DIV2A_BUILD_DIR:-$root/build}
"$root/scripts/build.sh" >&2
cd "$root"
"$build/div2a" run scenarios/paper_machine.json --out results/frame
"$build/div2a" run scenarios/prototype.json --out results/prototype
"$root/scripts/mri_scenario.sh"
"$root/scripts/bench.sh"
mkdir -p results/sweep_p results/sweep_sram
"$build/div2a" sweep scenarios/sweep_p.json --out results/sweep_p
"$build/div2a" sweep scenarios/sweep_sram.json --out results/sweep_sram
/usr/bin/python3 "$root/scripts/plot_sweeps.py"
