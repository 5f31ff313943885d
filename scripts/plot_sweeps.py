#!/usr/bin/python3
# Plots of the standard sweeps (Debian's python3-matplotlib; run with /usr/bin/python3, which has
# it, not a python3 earlier on PATH): frames per second against p, and Tmin and frames per second
# against SRAM access time for figures 3.7 and 3.8 and two corners.
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
results = os.path.join(root, "results")


def rows(path):
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(f) if r["status"] == "ok"]


def param(r, key):
    for item in r["parameters"].split(" "):
        k, _, v = item.partition("=")
        if k == key:
            return v.strip("'\"")
    raise KeyError(key)


def plot_p(path, out):
    data = sorted((int(param(r, "machine.p")), float(r["frames_per_second"])) for r in rows(path))
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([d[0] for d in data], [d[1] for d in data], "o-")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("image processors p")
    ax.set_ylabel("frames per second")
    ax.set_title("DIV2A frame rate against p (128^3 head, 128^2 px)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def plot_sram(path, out):
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
    series = {}
    for r in rows(path):
        key = (param(r, "voxel_processor.r3"), param(r, "voxel_processor.corner"))
        series.setdefault(key, []).append(
            (float(param(r, "voxel_processor.sram_access_ns")), float(r["vp_clock_period_ns"]), float(r["frames_per_second"])))
    for (r3, corner), pts in sorted(series.items()):
        pts.sort()
        label = ("fig. 3.8 (external R3)" if r3 == "external" else "fig. 3.7 (R3 in AG)") + ", " + corner
        a.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        b.plot([p[0] for p in pts], [p[2] for p in pts], "o-", label=label)
    a.set_xlabel("SRAM access time (ns)")
    a.set_ylabel("Tmin (ns)")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7)
    b.set_xlabel("SRAM access time (ns)")
    b.set_ylabel("frames per second")
    b.grid(True, alpha=0.3)
    fig.suptitle("Clocking options: Tmin and frame rate (p 16, 128^3 head)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    ok = True
    for name, fn in (("sweep_p", plot_p), ("sweep_sram", plot_sram)):
        src = os.path.join(results, name, "sweep.csv")
        if not os.path.exists(src):
            print(f"plot_sweeps: {src}: missing (run div2a sweep scenarios/{name}.json --out results/{name})", file=sys.stderr)
            ok = False
            continue
        fn(src, os.path.join(results, name + ".png"))
        print(f"plot_sweeps: wrote results/{name}.png")
    sys.exit(0 if ok else 1)
