"""Wall time of the paper case on a fixed wall: H/h = 0.5, dr = 0.008, 4 s simulated.

    python bench/bench_paper_case.py [--dt 5e-4 | --dt auto] [--t-end 4] [--dr 0.008] [--repeats 1] [--threads N] [key=value ...]

Prints the wall time, the per-step median and the run's total of each phase (and the time outside
the solver's timers), the 90th/99th percentile of the per-step cost, steps, max runup R/h and max force ratio
(t > 0.3 s) with their times, the force maximum smoothed over 0.02 s (the validation's peak rule), the PPE residual reached (median and max), AMG setups and wall-guard
corrections, neighbour lists built. ``--dt auto`` is the case command's: each step 0.25 h / max |v|, capped at the static
CFL step 0.25 h / sqrt(g (h + H)) (or ``--dt-max``). key=value pairs override WaveTankConfig fields
(e.g. ``h_ratio=1.3 shifting_near_surface=1 density_relax=0.05``).
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from fluid_isph.diagnostics import smoothed_max  # noqa: E402 - the validation's force smoothing
from fluid_isph.solver import PHASES  # noqa: E402
from fluid_isph.wavetank import WaveTank  # noqa: E402
from overrides import fixed_wall_config  # noqa: E402 - bench/overrides.py, beside this script


def run(a):
    cfg = fixed_wall_config(a.dr, a.H_over_h, a.dt, a.overrides, t_end=a.t_end)
    if cfg.adaptive:
        cfg.dt = min(cfg.dt, a.dt_max)
    tank = WaveTank(cfg)
    s = tank.solver
    rec = {k: [] for k in PHASES}
    res, best = [], {"R": (-1, 0), "F": (-1, 0)}
    ts, fs = [], []
    t0 = time.perf_counter()
    while tank.t < a.t_end - 1e-12:
        before = dict(s.timers)
        o = tank.step(0.0, 0.0)
        for k in PHASES:
            rec[k].append(s.timers[k] - before[k])
        res.append(o["ppe_residual"])
        ts.append(o["t"])
        fs.append(o["force_ratio"])
        if o["runup"] > best["R"][0]:
            best["R"] = (o["runup"], o["t"])
        if o["t"] > 0.3 and o["force_ratio"] > best["F"][0]:
            best["F"] = (o["force_ratio"], o["t"])
        if a.log_every and s.n_step % a.log_every == 0:
            print(f"  step {s.n_step}: t = {o['t']:.4f} s, dt = {s.dt:.3e} s, PPE iterations "
                  f"{o['ppe_iterations']}, {time.perf_counter() - t0:.1f} s wall", flush=True)
    wall = time.perf_counter() - t0
    best["Fs"] = smoothed_max(np.array(ts), np.array(fs))
    return wall, s.n_step, rec, res, best, tank


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dt", default="5e-4", help="time step [s] or 'auto' (CFL-adaptive, capped at the static CFL limit)")
    ap.add_argument("--dt-max", type=float, default=1.0, help="with --dt auto: cap on the step [s] (default: the static CFL step)")
    ap.add_argument("--dr", type=float, default=0.008)
    ap.add_argument("--H-over-h", type=float, default=0.5)
    ap.add_argument("--t-end", type=float, default=4.0)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--log-every", type=int, default=0, help="print progress every N steps (0: never)")
    ap.add_argument("--threads", type=int, default=0, help="numba threads (default: numba's, i.e. all cores)")
    ap.add_argument("overrides", nargs="*", metavar="key=value", help="WaveTankConfig field overrides")
    a = ap.parse_args()
    if a.threads:
        import numba
        numba.set_num_threads(a.threads)
    walls = []
    for r in range(a.repeats):
        wall, n, rec, res, best, tank = run(a)
        walls.append(wall)
        print(f"repeat {r + 1}: {wall:.1f} s wall for {a.t_end} s simulated, {n} steps, "
              f"{tank.solver.fluid_rows.size} fluid particles")
    print(f"wall time median over {a.repeats}: {statistics.median(walls):.1f} s")
    print("per-step median [ms]: " + ", ".join(f"{k} {1e3 * statistics.median(v):.2f}" for k, v in rec.items())
          + f", total {1e3 * statistics.median([sum(x) for x in zip(*rec.values())]):.2f}")
    tot = {k: sum(v) for k, v in rec.items()}
    print("per-phase total [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in tot.items())
          + f", sum {sum(tot.values()):.1f}, outside the solver's timers {walls[-1] - sum(tot.values()):.1f}")
    slow = sorted(sum(x) for x in zip(*rec.values()))
    print(f"per-step total [ms]: 90th percentile {1e3 * slow[int(0.9 * (len(slow) - 1))]:.1f}, "
          f"99th {1e3 * slow[int(0.99 * (len(slow) - 1))]:.1f}, max {1e3 * slow[-1]:.1f}")
    print(f"max R/h {best['R'][0] / tank.depth:.4f} at t = {best['R'][1]:.4f} s; "
          f"max F* {best['F'][0]:.4f} at t = {best['F'][1]:.4f} s; max F* smoothed over 0.02 s "
          f"{best['Fs'][0]:.4f} at t = {best['Fs'][1]:.4f} s")
    print(f"PPE relative residual median {statistics.median(res):.2e}, max {max(res):.2e}; "
          f"AMG setups {tank.solver.pressure.n_setups}; neighbour lists built {tank.solver.n_neighbour_builds}; wall-guard corrections {tank.solver.guard_hits}; "
          f"mean dt {a.t_end / n:.3e} s")


if __name__ == "__main__":
    main()
