#!/usr/bin/python3
"""div2a search against the grid (docs/search.md, "Against the grid"): on sweep_cost.json's design
space (p x SRAM grade x DSP grade, 60 points, the clock at Tmin, 128^3 head at 128^2 pixels) the
grid's sweep and, for each seed, scenarios/search/cheapest_10fps.json (TPE: the least cost at >= 10
frames/s) and scenarios/search/cost_front.json (TPE, and NSGA-II beside it: cost against frames/s)
with a third of the grid's evaluations; compares the cheapest configuration found and the front's
hypervolume with the grid's; and cheapest_20fps.json, which no grid point meets, for what the search
says then. A search or grid already in OUT (trials.csv, sweep.csv) is read, not run again; each
search's trials/ and study.db and the grid's runs are removed at the end unless --keep. --large-budget N also searches a larger space (ilv, rays in flight, link speed, both FIFO depths)
with N evaluations (200 for results/search/). Writes OUT/README.md (the tables), OUT/summary.csv, OUT/grid/ and OUT/<search>_seed<s>/.

Usage: scripts/search_vs_grid.py [--out results/search] [--jobs 2] [--seeds 5] [--large-budget 200] [--grid DIR] [--bin build/div2a]
"""

import argparse
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHEAPEST = os.path.join(ROOT, "scenarios", "search", "cheapest_10fps.json")
INFEASIBLE = os.path.join(ROOT, "scenarios", "search", "cheapest_20fps.json")


def target_of(path):
    """The frames/s a cheapest search's file asks for ("frames_per_second >= x")."""
    (c,) = json.load(open(path))["constraints"]
    col, op, x = c.split()
    assert (col, op) == ("frames_per_second", ">=")
    return float(x)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def hypervolume(points, ref_cost):
    """The area of (cost, frames/s) that the points dominate, cost minimised and frames/s
    maximised, against the reference point (ref_cost, 0 frames/s)."""
    pts = sorted((c, f) for c, f in points if c < ref_cost and f > 0)
    area, best = 0.0, 0.0
    for i, (c, f) in enumerate(pts):  # sweep cost upwards: each step adds the frames/s gained so far
        best = max(best, f)
        nxt = pts[i + 1][0] if i + 1 < len(pts) else ref_cost
        area += (nxt - c) * best
    return area


def configuration(r, keys):
    return tuple(str(r[k]) for k in keys)


def run_search(binary, spec_path, seed, out, jobs, changes=None, answers=None):
    spec = json.load(open(spec_path))
    spec["seed"] = seed
    spec.update(changes or {})
    os.makedirs(os.path.dirname(out), exist_ok=True)
    path = out + ".json"
    # The scenario as a path from the written search file, which div2a search resolves from there:
    # the results name no folder of the machine that made them.
    scenario = os.path.join(os.path.dirname(os.path.abspath(spec_path)), spec["scenario"])
    spec["scenario"] = os.path.relpath(scenario, os.path.dirname(os.path.abspath(path)))
    if os.path.isfile(os.path.join(out, "trials.csv")):  # made by an earlier run of this script (pruned)
        return spec, rows(os.path.join(out, "trials.csv"))
    with open(path, "w") as f:
        json.dump(spec, f, indent=2)
    cmd = [binary, "search", path, "--out", out, "--jobs", str(jobs)] + (["--answers", answers] if answers else [])
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise SystemExit("search_vs_grid.py: %s: %s" % (path, done.stderr.strip()))
    return spec, rows(os.path.join(out, "trials.csv"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "search"))
    ap.add_argument("--jobs", default=2, type=int)
    ap.add_argument("--seeds", default=5, type=int)
    ap.add_argument("--large-budget", type=int, default=0, help="evaluations of the larger space's search (0: none)")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "div2a"))
    ap.add_argument("--grid", help="a finished sweep of scenarios/sweep_cost.json to read (default: OUT/grid, swept if missing)")
    ap.add_argument("--keep", action="store_true", help="keep each search's trials/ and study.db and the grid's runs")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    keys = ["machine.p", "voxel_processor.sram_access_ns", "dsp.cycle_ns"]

    grid_dir = os.path.abspath(a.grid) if a.grid else os.path.join(out, "grid")
    if not os.path.isfile(os.path.join(grid_dir, "sweep.csv")):
        subprocess.run([a.bin, "sweep", os.path.join(ROOT, "scenarios", "sweep_cost.json"), "--out", grid_dir, "--jobs",
                        str(a.jobs)], check=True, stdout=subprocess.DEVNULL)
    grid = [r for r in rows(os.path.join(grid_dir, "sweep.csv")) if r["status"] == "ok"]
    gpts = [(float(r["cost_usd"]), float(r["frames_per_second"])) for r in grid]
    ref = 1.1 * max(c for c, _ in gpts)
    grid_hv = hypervolume(gpts, ref)
    target = target_of(CHEAPEST)
    feasible = [r for r in grid if float(r["frames_per_second"]) >= target]
    cheapest = min(feasible, key=lambda r: float(r["cost_usd"]))
    cheapest_cfg = configuration(cheapest, keys)
    budget = len(grid) // 3

    lines = []
    summary = []
    for seed in range(1, a.seeds + 1):
        spec, trials = run_search(a.bin, CHEAPEST, seed, os.path.join(out, "cheapest_seed%d" % seed), a.jobs,
                                  answers=grid_dir)
        evaluated = [t for t in trials if t["state"] != "repeat"]
        found_at = next((i + 1 for i, t in enumerate(evaluated) if configuration(t, keys) == cheapest_cfg), None)
        best = json.load(open(os.path.join(out, "cheapest_seed%d" % seed, "best.json")))
        best_cfg = (str(best["machine"]["p"]), str(best["voxel_processor"]["sram_access_ns"]), str(best["dsp"]["cycle_ns"]))
        fronts = {}
        # cost_front.json (TPE) and the same with NSGA-II, at the budget and at twice it (to see where
        # the hypervolume comes within 2 % of the grid's).
        for tag, changes in (("front", {}), ("front_nsga2", {"sampler": "nsga2"}), ("front2x", {"budget": 2 * budget}),
                             ("front2x_nsga2", {"sampler": "nsga2", "budget": 2 * budget})):
            spec, trials = run_search(a.bin, os.path.join(ROOT, "scenarios", "search", "cost_front.json"), seed,
                                      os.path.join(out, "%s_seed%d" % (tag, seed)), a.jobs, changes, answers=grid_dir)
            pts = [(float(t["cost_usd"]), float(t["frames_per_second"])) for t in trials if t["state"] == "ok"]
            within = next((k for k in range(1, len(pts) + 1) if hypervolume(pts[:k], ref) >= 0.98 * grid_hv), None)
            fronts[tag] = (len(pts), hypervolume(pts, ref), within)
        n_f, hv, _ = fronts["front"]
        summary.append({"seed": seed, "cheapest_evaluations": len(evaluated), "cheapest_found": best_cfg == cheapest_cfg,
                        "cheapest_found_at_evaluation": found_at or "", "best_p_sram_dsp": " ".join(best_cfg),
                        "front_evaluations": n_f, "hypervolume": round(hv, 1), "hypervolume_of_grid": round(hv / grid_hv, 4),
                        "nsga2_hypervolume_of_grid": round(fronts["front_nsga2"][1] / grid_hv, 4),
                        "within_2pc_at_evaluation": fronts["front2x"][2] or "",
                        "nsga2_within_2pc_at_evaluation": fronts["front2x_nsga2"][2] or ""})

    # The grid answers the searches' trials (the model is deterministic); seed 1's TPE search is also
    # run with every trial simulated, and must give the same trials.csv.
    run_search(a.bin, CHEAPEST, 1, os.path.join(out, "cheapest_seed1_simulated"), a.jobs)
    # The paper's 20 frames/s, which no grid point meets: the search says so and names the closest.
    _, none_trials = run_search(a.bin, INFEASIBLE, 1, os.path.join(out, "cheapest20_seed1"), a.jobs, answers=grid_dir)
    none_ok = [t for t in none_trials if t["state"] == "ok"]
    none_met = [t for t in none_ok if float(t["frames_per_second"]) >= target_of(INFEASIBLE)]
    none_closest = max(none_ok, key=lambda t: float(t["frames_per_second"]))
    same = open(os.path.join(out, "cheapest_seed1_simulated", "trials.csv")).read() == \
        open(os.path.join(out, "cheapest_seed1", "trials.csv")).read()
    with open(os.path.join(out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(summary)
    med = lambda k: statistics.median(float(s[k]) for s in summary)
    found = sum(1 for s in summary if s["cheapest_found"])
    lines += ["# div2a search against the grid", "",
              "Made by `scripts/search_vs_grid.py` (docs/search.md, \"Against the grid\"). The design space of",
              "`scenarios/sweep_cost.json`: p {4, 8, 16, 32} x SRAM {10, 15, 20, 25, 35} ns (the clock at Tmin) x",
              "DSP cycle {33, 40, 50} ns, 128^3 head at 128^2 pixels, ilv 1, one ray in flight: %d grid points" % len(grid),
              "(`%s/sweep.csv`). Each search has a budget of %d evaluations (a third of the grid): distinct" % (
                  os.path.relpath(grid_dir, out) if not a.grid else os.path.basename(grid_dir), budget),
              "configurations; a trial repeating one is answered from it and not counted. The grid's rows answer",
              "the trials (`div2a search --answers`: the model is deterministic); seed 1's TPE search run with every",
              "trial simulated (`cheapest_seed1_simulated/`) gives %s trials.csv." % (
                  "the same" if same else "a DIFFERENT"), "",
              "Grid: cheapest at >= %g frames/s: p %s, SRAM %s ns, DSP %s ns ($%s, %s frames/s); front hypervolume %.1f"
              % (target, cheapest["machine.p"], cheapest["voxel_processor.sram_access_ns"], cheapest["dsp.cycle_ns"],
                 cheapest["cost_usd"], cheapest["frames_per_second"], grid_hv),
              "($ x frames/s against cost %.0f $, 0 frames/s). With the counted DSP software the grid's fastest point"
              " gives %s frames/s, so the paper's 20 frames/s has no answer here: `cheapest20_seed1/`"
              " (`cheapest_20fps.json`, seed 1) %s and names the closest trial, p %s, SRAM %s ns, DSP %s ns"
              " (%s frames/s); the comparison asks for 10 frames/s (`cheapest_10fps.json`)." % (
                  ref, max((r["frames_per_second"] for r in grid), key=float),
                  "finds none" if not none_met else "WRONGLY finds %d" % len(none_met),
                  none_closest["machine.p"], none_closest["voxel_processor.sram_access_ns"], none_closest["dsp.cycle_ns"],
                  none_closest["frames_per_second"]), "",
              "| seed | cheapest (TPE): evaluations | found the grid's cheapest | at evaluation | best p, SRAM, DSP | "
              "front: evaluations | hypervolume / grid's, TPE | the same, NSGA-II | within 2 % at evaluation, TPE | "
              "the same, NSGA-II |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for s in summary:
        lines.append("| %d | %d | %s | %s | %s | %d | %.4f | %.4f | %s | %s |" % (
            s["seed"], s["cheapest_evaluations"], "yes" if s["cheapest_found"] else "no", s["cheapest_found_at_evaluation"] or "-",
            s["best_p_sram_dsp"], s["front_evaluations"], s["hypervolume_of_grid"], s["nsga2_hypervolume_of_grid"],
            s["within_2pc_at_evaluation"] or "-", s["nsga2_within_2pc_at_evaluation"] or "-"))
    medw = lambda k: statistics.median(float(s[k]) if s[k] != "" else math.inf for s in summary)
    lines += ["", "Median of %d seeds: the grid's cheapest found by %d of %d; the front's hypervolume %.4f of the grid's "
              "with TPE (goal: at least 0.98), %.4f with NSGA-II, with %g evaluations of %d. Within 2 %% of the grid's "
              "(searches of twice the budget, `front2x*`): at evaluation %g (TPE) and %g (NSGA-II), the median." % (
                  a.seeds, found, a.seeds, med("hypervolume_of_grid"), med("nsga2_hypervolume_of_grid"), med("front_evaluations"),
                  len(grid), medw("within_2pc_at_evaluation"), medw("nsga2_within_2pc_at_evaluation")),
              "`<search>_seed<s>/` holds each search's `trials.csv`, `front.csv`, `front.png`, `best.json` and "
              "`search.json` (the file it ran)."]

    if a.large_budget:
        axes = {"machine.p": {"values": [4, 8, 16, 32]}, "machine.ilv": {"values": [1, 2]},
                "voxel_processor.sram_access_ns": {"values": [10, 15, 20, 25, 35]}, "dsp.cycle_ns": {"values": [33, 40, 50]},
                "dsp.rays_in_flight": {"int": [1, 8]}, "link.bytes_per_second": {"values": [5e6, 1e7, 2e7, 4e7]},
                "voxel_processor.instruction_fifo_depth": {"values": [2, 4, 8, 15]},
                "voxel_processor.result_fifo_depth": {"values": [8, 16, 30, 63]}}
        points = 4 * 2 * 5 * 3 * 8 * 4 * 4 * 4
        spec, trials = run_search(a.bin, INFEASIBLE, 1, os.path.join(out, "large_seed1"), a.jobs,
                                  {"axes": axes, "budget": a.large_budget, "batch": 2})
        ok = [t for t in trials if t["state"] == "ok"]
        failed = [t for t in trials if t["state"] == "failed"]
        feas = [t for t in ok if float(t["frames_per_second"]) >= target_of(INFEASIBLE)]
        best = min(feas, key=lambda t: float(t["cost_usd"])) if feas else None
        lines += ["", "## A larger space", "",
                  "The paper's question, the least cost at >= 20 frames/s (`cheapest_20fps.json`), over the first space "
                  "with ilv {1, 2}, rays in flight 1..8, link {5, 10, 20, 40} Mbyte/s, instruction FIFO {2, 4, 8, 15} and "
                  "result FIFO {8, 16, 30, 63} added: %d grid points; %d evaluations (seed 1, `large_seed1/`, every trial "
                  "simulated): %d ran, %d failed (refused configurations, e.g. ilv 2 at p 32), %d met 20 frames/s." % (
                      points, a.large_budget, len(ok), len(failed), len(feas))]
        if best:
            lines.append("Cheapest found: " + ", ".join("%s %s" % (k, best[k]) for k in axes) +
                         " ($%s, %s frames/s); the first space has no configuration at 20 frames/s, its cheapest at %g "
                         "frames/s costs $%s." % (best["cost_usd"], best["frames_per_second"], target, cheapest["cost_usd"]))
        elif ok:
            fastest = max(ok, key=lambda t: float(t["frames_per_second"]))
            lines.append("None met it; the fastest trial: " + ", ".join("%s %s" % (k, fastest[k]) for k in axes) +
                         " ($%s, %s frames/s)." % (fastest["cost_usd"], fastest["frames_per_second"]))
    if not a.keep:  # what results/ keeps: each search's CSVs, front.png, best.json, search.json; the grid's sweep.csv
        for name in os.listdir(out):
            d = os.path.join(out, name)
            if os.path.isdir(os.path.join(d, "trials")):
                shutil.rmtree(os.path.join(d, "trials"))
                os.remove(os.path.join(d, "study.db"))
        for name in os.listdir(grid_dir) if not a.grid else []:
            if name.startswith("run") or name == "sweep.lock":
                p = os.path.join(grid_dir, name)
                shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
