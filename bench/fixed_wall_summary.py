"""Maximum runup and force peaks of finished fixed-wall runs, by the validation script's rules.

    python bench/fixed_wall_summary.py H_OVER_H DIR [DIR ...]

Each DIR is the ``--out`` folder of a ``python -m fluid_isph.cases.fixed_wall`` run of the given
H/h (fixed or ``--dt auto`` steps). Printed per run: the maximum R/h, its time and its error
against Su & Mirie (1980); the highest surface reading at each gauge over H, up to the time of the
runup maximum (the incident crest, before the reflected wave comes back); the raw and smoothed
force maxima and the force peaks, found as ``bench/validate_fixed_wall.py`` does (its
``force_peaks``: F* smoothed over ``--smooth`` s, prominence >= ``--prominence``, within 4 tau of
the runup maximum). A run with adaptive steps is
first resampled on a uniform 5e-4 s grid (linear interpolation), the validation runs' step, so
that the smoothing window and the peak rule mean the same there.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from validate_fixed_wall import DEPTH, force_peaks, runup_stats  # noqa: E402 - beside this script

from fluid_isph.cases import fixed_wall  # noqa: E402
from fluid_isph.theory import su_mirie_runup  # noqa: E402

GRID = 5e-4  # s


def load(path):
    import pandas as pd

    return {k: v.to_numpy(float) for k, v in pd.read_csv(path).items()}


def uniform(ts):
    """The time series on a uniform GRID from its first sample (itself when already uniform)."""
    t = ts["t"]
    dt = np.diff(t)
    if dt.size and np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        return ts, float(dt[0])
    tg = np.arange(t[0], t[-1] + 0.5 * GRID, GRID)
    return {k: np.interp(tg, t, v) for k, v in ts.items()}, GRID


def summary(eps, run_dir, smooth_s=0.02, prominence=0.05):
    raw = load(Path(run_dir) / "timeseries.csv")
    ts, dt = uniform(raw)
    res = {"ts": ts, "dt": dt, "raw": raw}  # the validation script's result layout
    R, t0 = runup_stats(res)
    fp = force_peaks(res, smooth_s, prominence)
    H = eps * DEPTH
    before = raw["t"] <= t0
    gauges = {k[5:]: float(v[before].max()) / H for k, v in raw.items() if k.startswith("eta_x")}
    peaks = [(float(fp["fs"][i]), float((ts["t"][i] - t0) / fp["tau"]), float(p))
             for i, p in zip(fp["peaks"], fp["prom"])]
    raw_max = float(raw["force_ratio"][raw["t"] > fixed_wall.SETTLE_TIME].max())  # before resampling
    return {"steps": raw["t"].size, "R": R, "t_R": t0, "err": R / su_mirie_runup(eps) - 1.0, "gauges": gauges,
            "raw_max": raw_max, "smooth_max": fp["smooth_max"], "peaks": peaks}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("H_over_h", type=float)
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--smooth", type=float, default=0.02, help="force smoothing window [s] (default 0.02)")
    ap.add_argument("--prominence", type=float, default=0.05, help="minimum peak prominence (default 0.05)")
    args = ap.parse_args(argv)
    print(f"H/h = {args.H_over_h:g}: Su & Mirie R/h = {su_mirie_runup(args.H_over_h):.4f}")
    for d in args.dirs:
        s = summary(args.H_over_h, d, args.smooth, args.prominence)
        crest = ", ".join(f"{x}: {v:.3f}" for x, v in s["gauges"].items())
        peaks = "; ".join(f"{f:.3f} at {tt:+.2f} tau (prominence {p:.3f})" for f, tt, p in s["peaks"])
        print(f"{d}: {s['steps']} steps; max R/h {s['R']:.4f} at {s['t_R']:.4f} s ({100 * s['err']:+.1f} %); "
              f"gauge maxima over H {crest}; max F* raw {s['raw_max']:.3f}, smoothed {s['smooth_max']:.4f}; "
              f"{len(s['peaks'])} peak(s): {peaks}")


if __name__ == "__main__":
    main()
