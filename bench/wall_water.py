"""The water in front of the seawall around the runup maximum, from a fixed-wall run's snapshots.

    python bench/wall_water.py RUN_DIR [--from 2.3]

RUN_DIR is a `fluid_isph.cases.fixed_wall` output folder written with `--snapshot-every` (its
`timeseries.csv`, `snapshots/particles.pvd` and the VTU files; dr is read from the start lattice).
For every snapshot from ``--from`` seconds on, the highest fluid particle (plus dr/2, as the gauge
does) in bands 8 mm wide at 0-8, 8-16, ..., 64-96 mm from the face, in metres so that two spacings
read the same places. Printed: the snapshot where the *mound* (the median of the bands from 8 to
96 mm) is highest, its bands, and the case's gauge maximum (the top of the connected column within
2 dr of the face). A gauge maximum well above the mound is a column or a particle standing above
the water beside it, a fraction of dr that does not converge with dr.
"""
import argparse
import re
import sys
from pathlib import Path

import meshio
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fixed_wall_summary import load  # noqa: E402 - beside this script

EDGES_MM = (0, 8, 16, 24, 32, 48, 64, 96)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python bench/wall_water.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--from", dest="t_from", type=float, default=2.3, help="first snapshot time read [s] (default 2.3)")
    ap.add_argument("--depth", type=float, default=0.2, help="still-water depth [m] (default 0.2)")
    args = ap.parse_args(argv)
    d, depth = args.run_dir, args.depth
    pvd = (d / "snapshots" / "particles.pvd").read_text()
    entries = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)
    if not entries:
        raise SystemExit(f"error: no snapshots listed in {d / 'snapshots' / 'particles.pvd'}")
    first = meshio.read(d / "snapshots" / entries[0][1])
    fluid0 = first.points[first.point_data["kind"] == 0]
    dr = float(np.median(np.diff(np.unique(np.round(fluid0[:, 0], 9)))))
    face = fluid0[:, 0].max() + 0.5 * dr
    edges = np.asarray(EDGES_MM) * 1e-3
    best = None
    for t, name in entries:
        t = float(t)
        if t < args.t_from:
            continue
        m = meshio.read(d / "snapshots" / name)
        k = m.point_data["kind"] == 0
        x, y = m.points[k, 0], m.points[k, 1]
        s = face - x
        # a band narrower than dr can hold no particle column (nan)
        tops = np.array([y[sel].max() if (sel := (s >= lo) & (s < hi)).any() else np.nan
                         for lo, hi in zip(edges[:-1], edges[1:])])
        tops = (tops + 0.5 * dr - depth) / depth
        mound = float(np.nanmedian(tops[1:]))
        if best is None or mound > best[0]:
            best = (mound, t, tops)
    if best is None:
        raise SystemExit(f"error: no snapshot at t >= {args.t_from} s")
    ts = load(d / "timeseries.csv")
    i = int(np.argmax(ts["runup_over_h"]))
    bands = ", ".join(f"{lo}-{hi}" for lo, hi in zip(EDGES_MM[:-1], EDGES_MM[1:]))
    print(f"{d}: dr = {dr:.6g} m")
    print(f"  gauge maximum R/h {ts['runup_over_h'][i]:.4f} at {ts['t'][i]:.3f} s")
    print(f"  highest mound R/h {best[0]:.4f} at {best[1]:.3f} s; tops/h in bands {bands} mm: "
          + " ".join(f"{v:.4f}" for v in best[2]))


if __name__ == "__main__":
    main()
