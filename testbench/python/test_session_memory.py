"""A Python session's memory on the paper's machine (docs/performance.md: peak within 2 times the
budget): the loading the module keeps for the next run of the same volume is the banks' own
storage, not a second copy, and the volume it keeps is shared with it and with the golden
renderer. Two runs of the paper's volume in a fresh interpreter; the second reuses the loading and
writes the same stats.json."""
import os
import subprocess
import sys
import textwrap

SRC = os.environ["DIV2A_SOURCE_DIR"]
PAPER = os.path.join(SRC, "scenarios", "paper_machine.json")
# 16 processors x 8 banks x 262,144 words x 3 bytes, plus the 256^3 volume at 3 bytes a voxel.
BUDGET = 16 * 8 * 262144 * 3 + 256 ** 3 * 3  # bytes: 151 MB


def test_two_runs_of_the_paper_volume_stay_within_twice_the_budget(tmp_path):
    # Few pixels: the frame is quick, and what the session holds (the volume, its banks, the kept
    # loading) does not depend on them. A fresh interpreter: the peak is this session's alone.
    script = textwrap.dedent(f"""
        import re, div2a
        for out in ("one", "two"):
            r = div2a.run({PAPER!r}, set={{"view.pixels": 32}}, out={str(tmp_path)!r} + "/" + out)
            assert r.ok, r.report
            print(out, "reused" if "loading: the voxel memories" in r.report else "loaded")
        status = open("/proc/self/status").read()
        print("peak_kb", re.search(r"VmHWM:\\s+(\\d+)", status).group(1))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split("\n")
    assert "one loaded" in lines and "two reused" in lines, done.stdout
    with open(tmp_path / "one" / "stats.json", "rb") as a, open(tmp_path / "two" / "stats.json", "rb") as b:
        assert a.read() == b.read()
    peak = int(next(line for line in lines if line.startswith("peak_kb")).split()[1]) * 1024
    # About 280 MB; a kept copy of the banks would add 100 MB, one more copy of the volume 50 MB.
    assert peak < 2 * BUDGET, f"peak {peak / 1e6:.0f} MB, budget {BUDGET / 1e6:.0f} MB"
