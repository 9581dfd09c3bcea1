"""The fixed-wall tank at rest: paddle and seawall held, no wave. Does the water stay still?

    python bench/still_tank.py --t-end 2 --out DIR [--damp-until T --damp-tau TAU] [CASE OPTIONS ...]

Builds the tank of ``python -m fluid_isph.cases.fixed_wall`` (every option not listed here is
passed on to it, e.g. ``--dr 0.008 --dt auto --h-ratio 1.3``; ``--H-over-h`` only sizes the
paddle's stroke, and so the fluid's length, since the paddle never moves), starts it from the
hydrostatic pressure as the case does, and steps it with both walls held still. Every
``--every`` seconds it reports the fastest fluid particle, the mean kinetic energy per unit mass
and the free surface: the top of each particle column (highest particle centre + dr/2) minus the
still-water depth, in particle spacings, as mean / std over each of the ``--regions`` x-ranges, and
the two columns at the seawall, which the runup rule reads. It also reports the lattice's
disorder by depth: the RMS horizontal displacement from the start lattice (minus each row's mean,
in dr) of the particles that start in the ``--disorder-x`` range, for the bottom three rows, the
middle row and the top row (docs/validation.md, session 15: the break-up starts at the bottom).

With ``--damp-until T`` every fluid velocity is multiplied by exp(-dt / TAU) after each step
until t = T (a settling phase as SPH users run before a wave; TAU from ``--damp-tau``), and the
run goes on undamped to ``--t-end``.

Writes DIR/still_tank.csv (one row per report) and prints the same rows.
"""
import argparse
import csv
import io
import sys
from pathlib import Path

import numpy as np


def column_tops(x, y, x0, x1, dr, depth):
    """Top of each dr-wide particle column in [x0, x1) minus ``depth`` (NaN for an empty column)."""
    n = int(round((x1 - x0) / dr))
    k = np.floor((x - x0) / dr).astype(np.int64)
    sel = (k >= 0) & (k < n)
    tops = np.full(n, -np.inf)
    np.maximum.at(tops, k[sel], y[sel])
    tops[~np.isfinite(tops)] = np.nan
    return tops + 0.5 * dr - depth


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--t-end", type=float, default=2.0, help="simulated time [s] (default 2)")
    ap.add_argument("--every", type=float, default=0.25, help="report interval [s] (default 0.25)")
    ap.add_argument("--regions", default="0.2,0.6,1.0,1.4,1.8,2.2",
                    help="edges x [m] of the surface regions; the last region ends at the seawall face")
    ap.add_argument("--disorder-x", default="0.6,1.8", metavar="X0,X1",
                    help="x-range [m] of the start positions for the disorder by row (default 0.6,1.8)")
    ap.add_argument("--damp-until", type=float, default=0.0, metavar="T", help="damp velocities until T [s] (default 0: never)")
    ap.add_argument("--damp-tau", type=float, default=0.05, metavar="TAU", help="damping time scale [s] (default 0.05)")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: numba's)")
    ap.add_argument("--out", type=Path, default=Path("runs/still_tank"), help="output folder (default runs/still_tank)")
    ours, case_args = ap.parse_known_args(argv)
    for name in ("t_end", "every", "damp_tau"):
        v = getattr(ours, name)
        if not (np.isfinite(v) and v > 0):
            ap.error(f"--{name.replace('_', '-')} = {v!r} is not allowed; it must be a finite number > 0")
    import numba

    from fluid_isph.cases import fixed_wall
    from fluid_isph.particles import FLUID

    if ours.threads:
        numba.set_num_threads(ours.threads)
    case_args = list(case_args)
    if "--H-over-h" not in case_args:
        case_args += ["--H-over-h", "0.01"]
    args = fixed_wall.parser().parse_args(case_args + ["--t-end", str(ours.t_end), "--out", str(ours.out)])
    # the tank-too-short warning is about a wave this script never makes
    tank = fixed_wall.setup(args, stderr=io.StringIO())
    s, P, dr = tank.solver, tank.P, tank.cfg.dr
    fluid = np.flatnonzero(P.kind == FLUID)
    face = tank.seawall_x0
    edges = [float(v) for v in ours.regions.split(",")] + [face]
    if any(b <= a for a, b in zip(edges, edges[1:])):
        ap.error(f"--regions = {ours.regions!r} is not allowed; the edges must increase and stay before the seawall "
                 f"face at x = {face:.4g} m")
    try:
        dx0, dx1 = (float(v) for v in ours.disorder_x.split(","))
    except ValueError:
        dx0 = dx1 = float("nan")
    if not (0.0 <= dx0 < dx1 <= face):
        ap.error(f"--disorder-x = {ours.disorder_x!r} is not allowed; it must be X0,X1 with 0 <= X0 < X1 <= {face:.4g} m")
    names = [f"[{a:.2f},{b:.2f}]" for a, b in zip(edges, edges[1:])]
    x0, y0 = P.x[fluid].copy(), P.y[fluid].copy()
    start_row = np.rint((y0 - y0.min()) / dr).astype(np.int64)
    top = int(start_row.max())
    picked = {"row0": 0, "row1": 1, "row2": 2, "mid": top // 2, "top": top}
    in_x = (x0 >= dx0) & (x0 < dx1)
    dis_rows = {k: np.flatnonzero(in_x & (start_row == r)) for k, r in picked.items()}
    cols = (["t", "vmax", "ke", "wall_col0", "wall_col1"] + [f"{n}_{q}" for n in names for q in ("mean", "std")]
            + [f"disorder_{k}" for k in picked])
    ours.out.mkdir(parents=True, exist_ok=True)
    print(f"still tank: dr {dr:g}, h/dr {tank.cfg.h_ratio:g}, kernel {tank.cfg.kernel}, {fluid.size} fluid particles; "
          f"surface in units of dr (mean/std of the column tops minus still water)")
    print(" ".join(cols))
    with open(ours.out / "still_tank.csv", "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(cols)
        next_report = ours.every
        while s.t < ours.t_end - 1e-12:
            s.set_wall_motion("paddle", (0.0, 0.0), (0.0, 0.0))
            s.set_wall_motion("seawall", (0.0, 0.0), (0.0, 0.0))
            s.step()
            if s.t <= ours.damp_until:
                fac = np.exp(-s.dt / ours.damp_tau)
                P.vx[fluid] *= fac
                P.vy[fluid] *= fac
            if s.t >= next_report - 1e-12:
                next_report += ours.every
                x, y = P.x[fluid], P.y[fluid]
                v2 = P.vx[fluid] ** 2 + P.vy[fluid] ** 2
                wall = column_tops(x, y, face - 2 * dr, face, dr, tank.depth)[::-1] / dr
                row = [s.t, float(np.sqrt(v2.max())), float(0.5 * v2.mean()), wall[0], wall[1]]
                for a, b in zip(edges, edges[1:]):
                    tops = column_tops(x, y, a, b, dr, tank.depth) / dr
                    row += [float(np.nanmean(tops)), float(np.nanstd(tops))]
                for sel in dis_rows.values():
                    d = P.x[fluid][sel] - x0[sel]
                    row.append(float(np.sqrt(np.mean((d - d.mean()) ** 2))) / dr)
                wr.writerow(row)
                fh.flush()
                print(f"{row[0]:.3f} {row[1]:.3g} {row[2]:.3g} " + " ".join(f"{v:+.2f}" for v in row[3:-5])
                      + " " + " ".join(f"{v:.1e}" for v in row[-5:]), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
