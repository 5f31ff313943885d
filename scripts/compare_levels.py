#!/usr/bin/python3
"""Benchmark (not a test): the loosely-timed voxel processor (evaluation level 3) against the fast
cycle-exact one (level 2) on the standard scenarios: each scenario run once at each level with the
CLI, the frame time's relative error, each component's busiest time (voxel processor, DSP work,
link, bus), the energy, and the wall times the CLI reports. Writes results/perf/loosely_timed.csv
(docs/performance.md, "Level 3 against level 2").

usage: compare_levels.py DIV2A [CSV]
"""
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ["small_test", "prototype", "paper_machine", "clocking_figure_3_7", "clocking_figure_3_8", "vp_bound",
             "rotation", "rotation_fast_dsp", "traces", "mri_brain"]
# Keys the loosely-timed level refuses (no waveform, no lockstep: docs/scheduler.md).
LT_SETS = ["voxel_processor.evaluation=\"loosely_timed\"", "trace.vcd=false", "checks.lockstep=false"]
WALL = re.compile(r"wall time: golden ([0-9.]+) s, machine load ([0-9.]+) s, machine frame ([0-9.]+) s")


def run(div2a, scenario, sets, out):
    cmd = [div2a, "run", os.path.join(ROOT, "scenarios", scenario + ".json"), "--no-progress", "--out", out]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{scenario}: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()[-400:]}")
    with open(os.path.join(out, "stats.json")) as f:
        stats = json.load(f)
    walls = [tuple(map(float, m)) for m in WALL.findall(p.stdout)]
    # A sequence prints one line per frame; the first frame's is the one the error compares.
    return stats, walls[0] if walls else (float("nan"),) * 3


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    div2a = sys.argv[1]
    path = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "results", "perf", "loosely_timed.csv")
    rows = []
    fields = ["frame_ms", "busiest_voxel_processor_ms", "busiest_dsp_work_ms", "busiest_link_ms", "bus_ms",
              "energy_per_frame_mj"]
    with tempfile.TemporaryDirectory() as tmp:
        for sc in SCENARIOS:
            if sc == "mri_brain" and not os.path.isdir("/usr/share/mricron"):
                print(f"{sc}: skipped (Debian's mricron-data is not installed)")
                continue
            fast, wf = run(div2a, sc, ["trace.vcd=false"] if sc == "traces" else [], os.path.join(tmp, sc + "_fast"))
            lt, wl = run(div2a, sc, LT_SETS, os.path.join(tmp, sc + "_lt"))
            if not (fast["bit_identical_to_golden"] and lt["bit_identical_to_golden"]):
                raise SystemExit(f"{sc}: a frame differs from the golden renderer")
            row = {"scenario": sc}
            for k in fields:
                a, b = fast[k], lt[k]
                row[f"{k}_fast"] = a
                row[f"{k}_loosely_timed"] = b
                row[f"{k}_error"] = (b - a) / a if a else 0.0
            row["golden_s"], row["fast_load_s"], row["fast_frame_s"] = wf
            row["loosely_timed_load_s"], row["loosely_timed_frame_s"] = wl[1], wl[2]
            row["fast_over_golden"] = (wf[1] + wf[2]) / wf[0] if wf[0] else float("nan")
            row["loosely_timed_over_golden"] = (wl[1] + wl[2]) / wl[0] if wl[0] else float("nan")
            rows.append(row)
            print(f"{sc:22s} frame {fast['frame_ms']:10.3f} ms  loosely timed {lt['frame_ms']:10.3f} ms  "
                  f"error {100 * row['frame_ms_error']:+.4f} %  VP busy {100 * row['busiest_voxel_processor_ms_error']:+.4f} %  "
                  f"energy {100 * row['energy_per_frame_mj_error']:+.4f} %  wall/golden {row['fast_over_golden']:.2f} -> "
                  f"{row['loosely_timed_over_golden']:.2f}")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    worst = max(abs(r["frame_ms_error"]) for r in rows)
    print(f"largest frame-time error {100 * worst:.4f} % over {len(rows)} scenarios; wrote {path}")


if __name__ == "__main__":
    main()
