"""The fixed-wall case with a kernel-interpolated surface gauge beside the case's own rule.

    python bench/kernel_gauge.py --H-over-h 0.5 --t-end 2.6 --out DIR [--threads 1] [CASE OPTIONS ...]

Runs ``python -m fluid_isph.cases.fixed_wall`` (every option not listed here is passed on to it,
e.g. ``--dr 0.008 --dt auto --h-ratio 1.3``) and, after every step, reads the surface the way
DualSPHysics' MeasureTool does: along a vertical line, the height where the fluid's kernel sum
sum_j V_j W(r - r_j, h), with the run's kernel and h, falls to half its value at 0.3 h above the
floor on the same line (the wall's cut of the support divides out; on a resting lattice the half
level is the surface).
Lines at ``--wall-offsets`` particle spacings in front of the wall face and at ``--x`` positions.

Writes DIR/kernel_gauge.csv (t, the case's runup R/h, the kernel heights over h at each wall
offset, the case's gauge and the kernel gauge over h at each x) and prints: the mean still-water
reading over ``--rest`` (t0, t1), the maxima with their times, and the surface profile in front
of the wall at the time of the case's runup maximum.
"""
import argparse
import csv
import sys
from pathlib import Path

import numpy as np


def half_level(xp, x, y, h, kernel, vol, y_lo, y_hi, dy):
    """Height where sum_j vol W(|(xp, y) - r_j|, h) first falls below half its value at y_lo."""
    from fluid_isph.kernels import w

    sel = np.abs(x - xp) < 2.0 * h
    xs, ys_p = x[sel], y[sel]
    ys = np.arange(y_lo, y_hi, dy)
    r = np.hypot(xp - xs[None, :], ys[:, None] - ys_p[None, :])
    s = w(r.ravel(), h, kernel).reshape(r.shape).sum(axis=1) * vol
    below = np.flatnonzero(s < 0.5 * s[0])
    if below.size == 0 or below[0] == 0:
        return np.nan
    k = below[0]
    return ys[k - 1] + (0.5 * s[0] - s[k - 1]) / (s[k] - s[k - 1]) * dy


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--wall-offsets", default="0.5,1,1.5,2,3,4,6,8,12,16",
                    help="distances of the wall lines from the face, in particle spacings")
    ap.add_argument("--x", default="1.0,1.5,2.0", help="gauge lines at these x [m] (each must be a case gauge)")
    ap.add_argument("--rest", default="0.6,1.5", help="still-water window t0,t1 [s] for the mean reading at the wall")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: numba's)")
    ours, case_args = ap.parse_known_args(argv)
    import numba

    from fluid_isph.cases import fixed_wall

    if ours.threads:
        numba.set_num_threads(ours.threads)
    offs = [float(v) for v in ours.wall_offsets.split(",")]
    xs = [float(v) for v in ours.x.split(",")]
    t0, t1 = (float(v) for v in ours.rest.split(","))
    case_args = list(case_args)
    if "--gauges" not in case_args:
        case_args += ["--gauges", ",".join(f"{x:g}" for x in xs)]
    args = fixed_wall.parser().parse_args(case_args + ["--no-progress"])
    tank = fixed_wall.setup(args)
    dr, h, kernel, depth = tank.cfg.dr, tank.solver.cfg.h, tank.solver.cfg.kernel, tank.depth
    rows = []

    def on_step(tk, rd):
        P, fr = tk.P, tk.solver.fluid_rows
        x, y = P.x[fr], P.y[fr]
        face = tk.seawall_x0 + tk.wall_x
        wall = [half_level(face - d * dr, x, y, h, kernel, dr * dr, 0.3 * depth, 2.5 * depth, dr / 20) for d in offs]
        lines = [half_level(xp, x, y, h, kernel, dr * dr, 0.3 * depth, 2.0 * depth, dr / 20) for xp in xs]
        rule = [rd["gauges"][f"eta_x{xp:.2f}"] for xp in xs]
        rows.append([rd["t"], rd["runup"] / depth, *[(v - depth) / depth for v in wall],
                     *[v / depth for v in rule], *[(v - depth) / depth for v in lines]])

    code, tank, _ = fixed_wall.run(args, on_step=on_step, tank=tank)
    head = (["t", "runup_over_h"] + [f"kernel_wall_{d:g}dr" for d in offs] + [f"rule_x{x:.2f}" for x in xs]
            + [f"kernel_x{x:.2f}" for x in xs])
    out = Path(args.out)
    with open(out / "kernel_gauge.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(head)
        wr.writerows([[f"{v:.10g}" for v in r] for r in rows])
    a = np.array(rows)
    if a.size == 0:
        return code
    t = a[:, 0]
    n = len(offs)
    rest = (t >= t0) & (t <= t1)
    if rest.any():
        print(f"still water at the wall, mean over {t0:g}-{t1:g} s [h]: rule {a[rest, 1].mean():+.4f}, kernel "
              + ", ".join(f"{d:g} dr {v:+.4f}" for d, v in zip(offs, a[rest, 2:2 + n].mean(axis=0))))
    print("max R/h: rule {:.4f} at {:.4f} s; kernel ".format(a[:, 1].max(), t[np.argmax(a[:, 1])])
          + ", ".join(f"{d:g} dr {np.nanmax(a[:, 2 + i]):.4f} at {t[np.nanargmax(a[:, 2 + i])]:.4f} s"
                      for i, d in enumerate(offs)))
    j = int(np.argmax(a[:, 1]))
    print(f"profile at t = {t[j]:.4f} s [h]: " + ", ".join(f"{d:g} dr {v:.4f}" for d, v in zip(offs, a[j, 2:2 + n])))
    H = args.H_over_h
    print("crest over H up to the runup maximum: " + ", ".join(
        f"x = {x:g} m rule {a[:j + 1, 2 + n + i].max() / H:.4f}, kernel {np.nanmax(a[:j + 1, 2 + n + len(xs) + i]) / H:.4f}"
        for i, x in enumerate(xs)))
    return code


if __name__ == "__main__":
    sys.exit(main())
