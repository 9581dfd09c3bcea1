"""Hydrostatic tank (paper Fig. 4) through the case command: Eq. 14-15 force and bottom pressure."""
import csv
import math

import numpy as np
import pytest

from fluid_isph.cases import hydrostatic
from fluid_isph.particles import FLUID
from pools import one_thread_pool

DR = 0.01
DEPTHS = (0.2, 0.3, 0.4)


def _run(depth, out):
    """One tank through the case command in a worker process of :func:`tanks`: the exit code and
    the fluid particles' final positions (the time series is on disk in ``out``)."""
    args = hydrostatic.parser().parse_args(
        ["--depth", str(depth), "--dr", str(DR), "--t-end", "1.0", "--out", str(out), "--no-progress"])
    code, solver, _ = hydrostatic.run(args)
    P = solver.P
    f = P.kind == FLUID
    return code, P.x[f].copy(), P.y[f].copy()


@pytest.fixture(scope="module")
def tanks(tmp_path_factory):
    """The three tanks side by side in two one-thread processes."""
    outs = {d: tmp_path_factory.mktemp(f"hydrostatic_{d}") for d in DEPTHS}
    with one_thread_pool() as pool:
        yield {d: (outs[d], pool.submit(_run, d, outs[d])) for d in DEPTHS}


@pytest.mark.parametrize("depth", DEPTHS)
def test_hydrostatic_tank(depth, tanks):
    out, future = tanks[depth]
    code, xf, yf = future.result()
    assert code == 0
    with open(out / "timeseries.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {"t", "force_ratio", "p_bottom_ratio"} <= set(rows[0])
    t = np.array([float(r["t"]) for r in rows])
    assert math.isclose(t[-1], 1.0, rel_tol=1e-9) and len(t) == 1000
    late = t >= 0.3
    fr = np.array([float(r["force_ratio"]) for r in rows])[late]
    pb = np.array([float(r["p_bottom_ratio"]) for r in rows])[late]
    assert np.abs(fr - 1).max() < 0.02
    assert np.abs(pb - 1).max() < 0.02
    # the PPE was solved to its tolerance at every step
    assert max(float(r["ppe_residual"]) for r in rows) <= 1e-8 * 1.0001
    # no particle left the tank
    assert xf.min() > 0 and xf.max() < 0.5 and yf.min() > 0
    # surface flat to half a particle spacing
    smin = np.array([float(r["surface_min"]) for r in rows])[late]
    smax = np.array([float(r["surface_max"]) for r in rows])[late]
    assert (smax - smin).max() <= 0.5 * DR
    assert np.abs(smax - depth).max() <= 0.5 * DR and np.abs(smin - depth).max() <= 0.5 * DR
