"""What numba's compilation costs a first run, and what ``python -m fluid_isph.warmup`` saves.

    python bench/compile_time.py [--repeat 2]

Each repeat copies the package (fluid_isph only, no __pycache__) into a fresh temporary folder, so
numba's cache is empty, and times there, in separate processes:

1. ``python -m fluid_isph.warmup --part amg`` then ``--part sph``, one after the other (the cold
   compilation of each part alone);
2. in a second fresh copy, ``python -m fluid_isph.warmup`` (both parts side by side);
3. the same command again in that copy (every kernel loaded from the cache).

Printed: each timing per repeat and the medians.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def fresh_copy(root):
    dest = Path(root) / "pkg"
    shutil.copytree(REPO / "fluid_isph", dest / "fluid_isph", ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def timed(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(cwd))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fluid_isph.warmup", *args], cwd=cwd, env=env, check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python bench/compile_time.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=2, help="repeats, each with empty caches (default 2)")
    args = ap.parse_args(argv)
    rows = {"amg part alone, cold": [], "sph part alone, cold": [], "warmup, both parts side by side, cold": [],
            "warmup again, cache filled": []}
    for r in range(args.repeat):
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            pa, pb = fresh_copy(a), fresh_copy(b)
            rows["amg part alone, cold"].append(timed(["--part", "amg"], pa))
            rows["sph part alone, cold"].append(timed(["--part", "sph"], pa))
            rows["warmup, both parts side by side, cold"].append(timed([], pb))
            rows["warmup again, cache filled"].append(timed([], pb))
        print(f"repeat {r + 1}: " + "; ".join(f"{k} {v[-1]:.1f} s" for k, v in rows.items()), flush=True)
    print("medians:")
    for k, v in rows.items():
        print(f"  {k:40s} {statistics.median(v):7.1f} s")


if __name__ == "__main__":
    main()
