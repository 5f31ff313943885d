#!/usr/bin/python3
"""The headline answers with intervals (results/sensitivity/, docs/sensitivity.md): each answer again
over a Latin hypercube of the estimated inputs' ranges, taken from the key declarations.

  paper_machine/  the paper's machine: frames/s and what bounds it (both studies of div2a sensitivity)
  dsp_speed/      the DSP speed factor 20 frames/s needs, with the paper's links and links twice as fast
  cheapest/       the cheapest configuration at 20 frames/s of the cost sweeps, and whether it stays so

Usage: PYTHONPATH=build/python scripts/sensitivity_results.py [OUT] (default results), run by
scripts/regenerate_results.sh after the cost sweeps, whose sweep.csv files it reads. The runs use
the loosely-timed voxel processor (level 3, docs/scheduler.md), which gives these frames the same
statistics as level 2 in about half the time; the default point of each study is checked against
the committed level-2 figure. Environment: DIV2A_SENSITIVITY_SAMPLES (paper machine, default 32),
DIV2A_SPEED_SAMPLES (8), DIV2A_COST_SAMPLES (6), DIV2A_JOBS (2); DIV2A_SENSITIVITY_ONLY=paper_machine,...
runs only those studies; DIV2A_SENSITIVITY_RENDER_ONLY=1 makes their tables and plots again from
their samples.csv without running.
"""
import csv
import json
import math
import os
import shutil
import sys
import time

import div2a
import div2a_sensitivity as ds

LT = {"voxel_processor.evaluation": "loosely_timed"}
SPEED_FACTORS = [4, 8, 12, 16, 32]
LINKS = [20e6, 40e6]  # the C40's ports (SPRS038) and twice as fast
TARGET_FPS = 20.0  # the paper's goal (section 4)
CANDIDATE_FPS = 10.0  # configurations of the cost sweeps at least this fast at default are candidates


def env_int(name, default):
    return int(os.environ.get(name, default))


def prune(sweep_dir):
    """Keeps a study's sweep.csv and its sweep file (scenario.json); the runs' stats.json (48 KB each) are summed up
    in samples.csv and the study's files."""
    for name in os.listdir(sweep_dir):
        path = os.path.join(sweep_dir, name)
        if name.startswith("run") or name in ("sweep.lock", "sweep.scenario.json"):  # the latter: scenario.json again
            shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)


def fmt_interval(median, p5, p95):
    return "%.3g (5-95 %%: %.3g-%.3g)" % (median, p5, p95)  # three digits: a narrow interval stays visible


def check_default(what, got, committed):
    if committed is None or got is None:
        return
    if abs(got - committed) > 1e-5 * abs(committed):  # stats.json and sweep.csv give 6 digits
        sys.exit("sensitivity_results: %s: the default point gives %.6g frames/s against the committed %.6g" %
                 (what, got, committed))


def committed_fps(path, params=None):
    if params is None:
        with open(path) as f:
            return json.load(f)["frames_per_second"]
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["parameters"] == params:
                return float(r["frames_per_second"])
    return None


def paper_machine(out, jobs):
    n = env_int("DIV2A_SENSITIVITY_SAMPLES", 32)
    d = os.path.join(out, "paper_machine")
    if os.environ.get("DIV2A_SENSITIVITY_RENDER_ONLY"):  # the tables and plots again from samples.csv
        return ds.render(d)
    r = ds.sensitivity("scenarios/paper_machine.json", d, samples=n, seed=1, jobs=jobs, set=LT)
    check_default("paper_machine", r["defaults"]["frames_per_second"], committed_fps("results/paper_machine/stats.json"))
    for s in ("oat", "global"):
        prune(os.path.join(d, s))
    return r


def needed_factor(curve):
    """The speed factor at which the frame takes 1/20 s, from (factor, frame_ms) points: frame time
    linear in 1/factor between the two points around it (the DSPs' work scales as 1/factor; the
    other components' time does not). None when no sampled factor reaches it; the lowest factor
    when it is reached already there (a bound from above, said so)."""
    target_ms = 1000.0 / TARGET_FPS
    pts = sorted((f, ms) for f, ms in curve if ms is not None)
    if not pts:
        return None, "failed"
    if pts[0][1] <= target_ms:
        return pts[0][0], "at most"
    for (f0, m0), (f1, m1) in zip(pts, pts[1:]):
        if m1 <= target_ms:
            x0, x1 = 1.0 / f0, 1.0 / f1
            x = x0 + (target_ms - m0) * (x1 - x0) / (m1 - m0)
            return 1.0 / x, "interpolated"
    return None, "not reached"


def speed_rows(stats, n_points, varied, values):
    """One row per sample and link speed: the factor needed, frames/s and bound at each factor, and
    the sample's inputs."""
    k, l = len(SPEED_FACTORS), len(LINKS)
    rows = []
    for i in range(n_points):
        for li, link in enumerate(LINKS):
            curve, bounds, fps = [], {}, {}
            for fi, f in enumerate(SPEED_FACTORS):
                st = stats[i * k * l + fi * l + li]
                curve.append((f, ds.output_of(st, "frame_ms")))
                bounds[f] = ds.output_of(st, "bound_by")
                fps[f] = ds.output_of(st, "frames_per_second")
            need, how = needed_factor(curve)
            row = {"sample": "default" if i == 0 else i - 1, "link_bytes_per_second": link, "needed_speed_factor": need,
                   "how": how}
            for f, _ in curve:
                row["fps_at_%g" % f] = fps[f]
                row["bound_at_%g" % f] = bounds[f]
            for j, e in enumerate(varied):
                row[e["key"]] = 1.0 if i == 0 and e["factor"] else (e["default"] if i == 0 else values[i - 1][j])
            rows.append(row)
    return rows


def read_speed_rows(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {}
            for key, v in r.items():
                if key in ("sample", "how") or key.startswith("bound_at_"):
                    row[key] = v
                else:
                    row[key] = None if v == "" else float(v)
            rows.append(row)
    return rows


def dsp_speed(out, jobs):
    m = env_int("DIV2A_SPEED_SAMPLES", 8)
    d = os.path.join(out, "dsp_speed")
    os.makedirs(d, exist_ok=True)
    s, base = ds.base_scenario("scenarios/paper_machine.json", dict(LT, **{"dsp.rays_in_flight": 8}))
    varied, skipped = ds.split_estimates(div2a.estimates(div2a.Scenario(base)))
    values = ds.sample(varied, m, seed=2)
    points = [{}] + [{e["key"]: ds.setting(e, v[j]) for j, e in enumerate(varied)} for v in values]
    extra = {"dsp.speed_factor": SPEED_FACTORS, "link.bytes_per_second": LINKS}
    k, l = len(SPEED_FACTORS), len(LINKS)
    if os.environ.get("DIV2A_SENSITIVITY_RENDER_ONLY"):  # the tables and plots again from samples.csv
        rows = read_speed_rows(os.path.join(d, "samples.csv"))
        for r in rows:  # the sample's inputs: its seed's
            for j, e in enumerate(varied):
                if r.get(e["key"]) is None and r["sample"] != "default":
                    r[e["key"]] = values[int(r["sample"])][j]
    else:
        stats = ds.run_points(base, points, os.path.join(d, "sweep"), jobs, extra=extra)
        rows = speed_rows(stats, len(points), varied, values)
    answers = {link: [(r["needed_speed_factor"], r["how"]) for r in rows if r["sample"] != "default" and
                      r["link_bytes_per_second"] == link] for link in LINKS}
    ds.write_csv(os.path.join(d, "samples.csv"), rows, list(rows[0].keys()))
    check_default("dsp_speed", rows[0]["fps_at_8"], committed_fps("results/sweep_dsp_paper/sweep.csv",
                  "dsp.speed_factor=8 dsp.rays_in_flight=8 link.bytes_per_second=20e6"))
    result = {"samples": m, "seed": 2, "speed_factors": SPEED_FACTORS, "target_frames_per_second": TARGET_FPS,
              "method": "frame time linear in 1/speed factor between the sampled factors around 50 ms",
              "skipped": [e["key"] for e in skipped], "links": {}}
    for li, link in enumerate(LINKS):
        got = answers[link]
        reached = sorted(x for x, how in got if x is not None)
        default = rows[li]
        r = {"default": default["needed_speed_factor"], "default_how": default["how"], "reached_in": len(reached),
             "of": len(got)}
        if reached:
            # Samples that do not reach 20 frames/s at 32 times count as needing more than any reached.
            full = reached + [math.inf] * (len(got) - len(reached))
            r.update(median=ds._percentile(full, 50) if len(reached) * 2 > len(got) else None,
                     p5=ds._percentile(full, 5), p95=ds._percentile(full, 95) if len(reached) == len(got) else None,
                     min=reached[0], max=reached[-1])
        xs = [r2 for r2 in rows if r2["sample"] != "default" and r2["link_bytes_per_second"] == link]
        # The inputs with no effect on the paper machine's frames/s one at a time (the prices) are
        # not counted, whatever their rank correlation in so small a sample.
        shares = ds.summarize({e["key"]: [float(r2[e["key"]]) for r2 in xs] for e in varied},
                              {"frames_per_second": [r2["needed_speed_factor"] for r2 in xs]})
        shares = ds.mark_no_effect(shares, os.path.join(out, "paper_machine"))["frames_per_second"]
        r["inputs"] = {key: v for key, v in shares.get("inputs", {}).items() if v["told_apart"]}
        result["links"]["%g" % link] = r
    with open(os.path.join(d, "intervals.json"), "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    lines = ["# The DSP speed 20 frames/s needs: the paper's frame, 8 rays in flight", "",
             "A Latin hypercube of %d samples (seed 2) over the estimated inputs; for each sample and link speed the frame at "
             "speed factors %s, and the factor for 50 ms by frame time linear in 1/factor between the two around it." %
             (m, ", ".join("%g" % f for f in SPEED_FACTORS)), "",
             "| links | default | samples reaching 20 frames/s by %g x | median | 5-95 %% | range of those reached | "
             "inputs that matter (Spearman's rho, at least 2 / sqrt(samples) in size; prices left out) |" % SPEED_FACTORS[-1],
             "|---|---|---|---|---|---|---|"]
    for link in LINKS:
        r = result["links"]["%g" % link]
        dflt = "not reached" if r["default"] is None else "%.1f x" % r["default"]

        def x(v):
            return "-" if v is None else (">%g x" % SPEED_FACTORS[-1] if v == math.inf else "%.1f x" % v)
        if r["reached_in"]:
            band = "%s-%s" % (x(r.get("p5")), x(r.get("p95")) if r.get("p95") is not None else ">%g x" % SPEED_FACTORS[-1])
        else:
            band = "not reached"
        top = ", ".join("`%s` rho %.2f" % (key, v["rho"]) for key, v in r["inputs"].items()) or "-"
        lines.append("| %g Mbyte/s | %s | %d of %d | %s | %s | %s | %s |" % (
            link / 1e6, dflt, r["reached_in"], r["of"], x(r.get("median")) if r["reached_in"] else "not reached", band,
            ("%.1f-%.1f x" % (r["min"], r["max"])) if r["reached_in"] else "-", top))
    with open(os.path.join(d, "intervals.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    plot_speed(os.path.join(d, "intervals.png"), rows)
    prune(os.path.join(d, "sweep"))
    return result


def plot_speed(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(LINKS), figsize=(11, 4), squeeze=False)
    for ax, link in zip(axes[0], LINKS):
        for r in rows:
            if r["link_bytes_per_second"] != link:
                continue
            ys = [r["fps_at_%g" % f] for f in SPEED_FACTORS]
            if r["sample"] == "default":
                ax.plot(SPEED_FACTORS, ys, color="black", linewidth=2, label="estimates at default", zorder=3)
            else:
                ax.plot(SPEED_FACTORS, ys, color="tab:blue", alpha=0.4, linewidth=1)
        ax.axhline(TARGET_FPS, color="tab:red", linestyle="--", label="20 frames/s")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("DSP speed factor (times the C40)")
        ax.set_ylabel("frames per second")
        ax.set_title("links %g Mbyte/s: each sample a blue line" % (link / 1e6), fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def candidates(out):
    """The cost sweeps' configurations at least CANDIDATE_FPS frames/s at default, as key: value."""
    return [(c, f) for c, f in all_configurations(out) if f >= CANDIDATE_FPS]


def all_configurations(out):
    """Every configuration of the cost sweeps with its frames/s at default."""
    found = []
    for name in ("sweep_cost", "sweep_cost_rays"):
        with open(os.path.join(out, name, "sweep.csv")) as f:
            for r in csv.DictReader(f):
                if r["status"] == "ok":
                    config = {}
                    for item in r["parameters"].split(" "):
                        k, _, v = item.partition("=")
                        config[k] = json.loads(v)
                    config.setdefault("dsp.rays_in_flight", 1)
                    found.append((config, float(r["frames_per_second"])))
    return found


def label(config):
    """The parts of a configuration: rays in flight are the DSP's software and cost nothing, so
    configurations that differ only in them are one answer (the first to reach 20 frames/s)."""
    return "p %d, %g ns SRAM, %g ns DSP" % (config["machine.p"], config["voxel_processor.sram_access_ns"], config["dsp.cycle_ns"])


def label_rays(config):
    return "%s, %d in flight" % (label(config), config["dsp.rays_in_flight"])


def cheapest(sweeps, out, jobs):
    m = env_int("DIV2A_COST_SAMPLES", 6)
    d = os.path.join(out, "cheapest")
    os.makedirs(d, exist_ok=True)
    configs = candidates(sweeps)
    with open("scenarios/sweep_cost.json") as f:
        base = json.load(f)
    base.pop("sweep")
    base.setdefault("voxel_processor", {})["evaluation"] = "loosely_timed"
    varied, skipped = ds.split_estimates(div2a.estimates(div2a.Scenario(base)))
    values = ds.sample(varied, m, seed=3)
    samples = [{}] + [{e["key"]: ds.setting(e, v[j]) for j, e in enumerate(varied)} for v in values]
    if os.environ.get("DIV2A_SENSITIVITY_RENDER_ONLY"):  # the tables again from samples.csv
        with open(os.path.join(d, "samples.csv")) as f:
            rows = [dict(r, frames_per_second=float(r["frames_per_second"]), cost_usd=float(r["cost_usd"]))
                    for r in csv.DictReader(f)]
    else:
        points = [dict(c, **smp) for smp in samples for c, _ in configs]
        stats = ds.run_points(base, points, os.path.join(d, "sweep"), jobs)
        rows = []
        for i in range(len(samples)):
            for ci, (c, committed) in enumerate(configs):
                st = stats[i * len(configs) + ci]
                fps = ds.output_of(st, "frames_per_second")
                if i == 0:
                    check_default("cheapest: " + label_rays(c), fps, committed)
                rows.append({"sample": "default" if i == 0 else i - 1, "configuration": label_rays(c),
                             "parts": label(c), "frames_per_second": fps, "cost_usd": ds.output_of(st, "cost_usd"),
                             "bound_by": ds.output_of(st, "bound_by")})
    by_label = {label_rays(c): label(c) for c, _ in configs}
    committed = {label_rays(c): f for c, f in configs}
    ds.write_csv(os.path.join(d, "samples.csv"), rows, list(rows[0].keys()))
    fastest_other = max((f for c, f in all_configurations(sweeps) if f < CANDIDATE_FPS), default=0.0)

    def answer(target):
        """The cheapest candidate at `target` frames/s at default and in each sample, and how often the
        default's answer stays the cheapest."""
        winners, open_samples = [], []
        for i in range(len(samples)):
            name = "default" if i == 0 else str(i - 1)
            rs = [r for r in rows if str(r["sample"]) == name]
            best = None
            for r in rs:
                fps, cost = r["frames_per_second"], r["cost_usd"]
                if fps is not None and fps >= target and (best is None or cost < best[1]):
                    best = (by_label[r["configuration"]], cost, fps)
            winners.append(best)
            # A configuration outside the candidates (below CANDIDATE_FPS at default) could reach the
            # target only in a sample that speeds the candidates up by more than target / its frames/s.
            speedup = max(r["frames_per_second"] / committed[r["configuration"]] for r in rs)
            if i > 0 and fastest_other * speedup >= target:
                open_samples.append(i - 1)
        default, got = winners[0], winners[1:]
        none_label = "none reaches %g frames/s" % target
        counts = {}
        for w in got:
            counts[none_label if w is None else w[0]] = counts.get(none_label if w is None else w[0], 0) + 1
        costs = [w[1] for w in got if w is not None and default is not None and w[0] == default[0]]
        return {"target_frames_per_second": target,
                "default": None if default is None else {"configuration": default[0], "cost_usd": default[1],
                                                          "frames_per_second": default[2]},
                "stays_cheapest_in": sum(1 for w in got if w is not None and default is not None and w[0] == default[0]),
                "of": len(got), "no_candidate_reaches_in": sum(1 for w in got if w is None), "cheapest_by_samples": counts,
                "its_cost_usd": None if not costs else {"median": ds._percentile(costs, 50), "p5": ds._percentile(costs, 5),
                                                        "p95": ds._percentile(costs, 95)},
                "samples_a_non_candidate_might_reach": open_samples}

    # The paper's 20 frames/s, and the candidates' own threshold: with the counted software the cost
    # sweeps' fastest configurations give 10 to 11 frames/s, so the question at 20 may have no answer.
    at_target, at_candidate = answer(TARGET_FPS), answer(CANDIDATE_FPS)
    result = dict(at_target, samples=m, seed=3, candidates=[label_rays(c) for c, _ in configs],
                  candidate_rule="frames/s at least %g at default in results/sweep_cost and sweep_cost_rays" % CANDIDATE_FPS,
                  skipped=[e["key"] for e in skipped], fastest_other_frames_per_second=fastest_other,
                  at_candidate_frames_per_second=at_candidate)
    with open(os.path.join(d, "intervals.json"), "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    lines = ["# The cheapest configuration at %g frames/s (128^3 head, 128^2 pixels)" % TARGET_FPS, "",
             "Candidates: the %d configurations of `sweep_cost` and `sweep_cost_rays` at %g frames/s or more with the "
             "estimates at default; each again in %d samples of a Latin hypercube over the estimated inputs (seed 3). "
             "Rays in flight cost nothing: the configurations are their parts. The fastest configuration outside the "
             "candidates gives %.2f frames/s at default." % (len(configs), CANDIDATE_FPS, m, fastest_other)]
    for a in (at_target, at_candidate):
        t = a["target_frames_per_second"]
        lines += ["", "## At %g frames/s" % t, ""]
        dflt = a["default"]
        lines.append("At default: " + ("**%s**, $%s, %.2f frames/s." % (dflt["configuration"], format(round(dflt["cost_usd"]), ","),
                                                                           dflt["frames_per_second"]) if dflt else
                                      "**no configuration of the cost sweeps reaches %g frames/s**." % t))
        lines += ["", "| cheapest at %g frames/s | samples |" % t, "|---|---|"]
        lines += ["| %s | %d of %d |" % (k, v, a["of"]) for k, v in sorted(a["cheapest_by_samples"].items(), key=lambda x: -x[1])]
        if a["its_cost_usd"]:
            c = a["its_cost_usd"]
            lines += ["", "Its cost where it stays the cheapest: $%s (5-95 %%: %s-%s)." % (
                format(round(c["median"]), ","), format(round(c["p5"]), ","), format(round(c["p95"]), ","))]
        op = a["samples_a_non_candidate_might_reach"]
        lines += ["", ("In sample%s %s the candidates run fast enough that a configuration outside them might reach %g "
                       "frames/s too, so there the answer holds among the candidates only." % (
                           "s" if len(op) > 1 else "", ", ".join(str(x) for x in op), t)) if op else
                  "No sample speeds the candidates up enough for a configuration outside them to reach %g frames/s." % t]
    with open(os.path.join(d, "intervals.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    prune(os.path.join(d, "sweep"))
    return result


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results"
    jobs = env_int("DIV2A_JOBS", 2)
    top = os.path.join(out, "sensitivity")
    os.makedirs(top, exist_ok=True)
    t0 = time.time()
    only = os.environ.get("DIV2A_SENSITIVITY_ONLY", "paper_machine,dsp_speed,cheapest").split(",")
    summary = {}
    if os.path.exists(os.path.join(top, "summary.json")):  # a study run alone keeps the others' lines
        with open(os.path.join(top, "summary.json")) as f:
            summary = json.load(f)
    if "paper_machine" in only:
        r = paper_machine(top, jobs)
        fps = r["outputs"]["frames_per_second"]
        summary["paper_machine"] = {"frames_per_second": fmt_interval(fps["median"], fps["p5"], fps["p95"]),
                                    "default": r["defaults"]["frames_per_second"], "bound_by": r["outputs"]["bound_by"]["shares"],
                                    "first_input": next(iter(fps["inputs"]))}
        print("paper machine: %s frames/s; bound: %s (%.0f s)" % (summary["paper_machine"]["frames_per_second"],
                                                                   summary["paper_machine"]["bound_by"], time.time() - t0))
    if "dsp_speed" in only:
        summary["dsp_speed"] = dsp_speed(top, jobs)["links"]
        print("dsp speed: %s (%.0f s)" % (json.dumps(summary["dsp_speed"]), time.time() - t0))
    if "cheapest" in only:
        c = cheapest(out, top, jobs)
        keys = ("target_frames_per_second", "default", "stays_cheapest_in", "of", "cheapest_by_samples", "its_cost_usd")
        summary["cheapest"] = dict({k: c[k] for k in keys},
                                   at_candidate_frames_per_second={k: c["at_candidate_frames_per_second"][k] for k in keys})
        print("cheapest: %s (%.0f s)" % (json.dumps(summary["cheapest"]), time.time() - t0))
    if not os.environ.get("DIV2A_SENSITIVITY_RENDER_ONLY"):
        summary.setdefault("wall_seconds", {})
        summary["wall_seconds"][",".join(only)] = round(time.time() - t0)
    with open(os.path.join(top, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
