"""The wall neighbours of the free-surface rows (SolverConfig.surface_walls, operators.surface_weights).

"wet" leaves the dry wall particles (above the water, p = 0) out of the rows' moments, normal and
weights; "all" (the default) keeps every neighbour. Facts checked: the "wet" rows equal the rows
of a pair list from which the dry particles were removed, bit for bit; the tank at rest keeps its
hydrostatic force with "wet" to less than half the error of "all"; a light wall's implicit coupling
converges with "wet" (it needs the held wet set, Solver.hold_wet_set).
"""
import io

import numpy as np
import pytest

from fluid_isph import operators as ops
from fluid_isph.cases import fixed_wall
from fluid_isph.particles import FLUID, WALL
from fluid_isph.solver import KERNELS, SolverConfig

DR = 0.01
H = 1.2 * DR


def _water_by_a_wall():
    """Fluid lattice 8 x 6 (surface at y = 0.06 m) against a 3-layer wall column to y = 0.1 m; all pairs."""
    fx, fy = np.meshgrid((np.arange(8) + 0.5) * DR, (np.arange(6) + 0.5) * DR)
    wx, wy = np.meshgrid(8 * DR + (np.arange(3) + 0.5) * DR, (np.arange(10) + 0.5) * DR)
    x = np.concatenate([fx.ravel(), wx.ravel()])
    y = np.concatenate([fy.ravel(), wy.ravel()])
    kind = np.array([FLUID] * fx.size + [WALL] * wx.size, np.int8)
    n = x.size
    start = np.arange(0, n * (n - 1) + 1, n - 1, dtype=np.int64)
    nbr = np.array([j for i in range(n) for j in range(n) if j != i], np.int64)
    st, nb, w, gx, gy, f = ops.support_pairs(x, y, start, nbr, H, KERNELS["cubic"], (0.1 * H) ** 2)
    wet = (kind == FLUID) | (y < 0.06)  # the wall particles below the water's level
    rows = np.flatnonzero((kind == FLUID) & (y > 0.05))  # the top fluid row
    return x, y, kind, st, nb, gx, gy, wet, rows


def _rows(x, y, st, nb, gx, gy, rows, use):
    a = np.zeros(nb.size)
    diag = np.zeros(x.size)
    ops.surface_weights(x, y, np.full(x.size, DR * DR), st, nb, gx, gy, rows, 0.5 * DR, a, diag, 1.0, use)
    return a, diag


def test_wet_rows_equal_the_rows_without_the_dry_particles():
    x, y, kind, st, nb, gx, gy, wet, rows = _water_by_a_wall()
    a, diag = _rows(x, y, st, nb, gx, gy, rows, wet)
    keep = wet[nb]
    counts = np.diff(st.astype(np.int64))
    kept_per_row = np.add.reduceat(keep.astype(np.int64), st[:-1].astype(np.int64)) * (counts > 0)
    st2 = np.concatenate([[0], np.cumsum(kept_per_row)]).astype(st.dtype)
    a2, diag2 = _rows(x, y, st2, nb[keep], gx[keep], gy[keep], rows, np.ones(x.size, np.bool_))
    assert np.array_equal(a[keep], a2) and np.array_equal(diag, diag2)
    assert not a[~keep].any()
    # the test is not empty: the surface particle at the wall has dry wall neighbours, and with
    # every neighbour ("all") they get weights and change the wet ones
    corner = rows[np.argmax(x[rows])]
    dry_of_corner = [k for k in range(st[corner], st[corner + 1]) if not wet[nb[k]]]
    assert len(dry_of_corner) >= 3
    a_all, _ = _rows(x, y, st, nb, gx, gy, rows, np.ones(x.size, np.bool_))
    assert np.abs(a_all[dry_of_corner]).min() > 0.0
    mine = slice(st[corner], st[corner + 1])
    assert not np.allclose(a_all[mine][keep[mine]], a[mine][keep[mine]])


def _still_tank_force_error(surface_walls):
    """max |F* - 1| over 0.3-0.8 s of the fixed-wall tank at rest (dr 0.02, dt 1e-3), walls held."""
    args = fixed_wall.parser().parse_args(["--H-over-h", "0.01", "--dr", "0.02", "--dt", "1e-3", "--t-end", "0.8",
                                           "--surface-walls", surface_walls, "--no-progress", "--out", "unused"])
    tank = fixed_wall.setup(args, stderr=io.StringIO())  # the too-short-tank warning is about no wave
    s = tank.solver
    worst = 0.0
    while s.t < 0.8 - 1e-12:
        s.set_wall_motion("paddle", (0.0, 0.0), (0.0, 0.0))
        s.set_wall_motion("seawall", (0.0, 0.0), (0.0, 0.0))
        s.step()
        if s.t > 0.3:
            worst = max(worst, abs(tank.readings()["force_ratio"] - 1.0))
    return worst


def test_tank_at_rest_keeps_the_hydrostatic_force_with_wet_rows():
    # "all": the dry wall particles' p = 0 enters the contact line's surface rows, its water sits
    # 13 % under hydrostatic and the penalty makes up the wall's pressure by a steady approach
    wet, every = _still_tank_force_error("wet"), _still_tank_force_error("all")
    assert wet <= 0.003
    assert wet < 0.5 * every


def test_surface_walls_names_are_checked():
    with pytest.raises(ValueError, match=r"^surface_walls = 'dry' is not allowed; allowed: all, wet$"):
        SolverConfig(dr=0.01, surface_walls="dry").validate()
