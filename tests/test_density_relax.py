"""Density relaxation of the PPE source (SolverConfig.density_relax, solver.density_relaxation)."""
import numpy as np
import pytest

from fluid_isph import operators as ops
from fluid_isph.kernels import KERNELS, kernel_value, lattice_kernel_sum
from fluid_isph.neighbours import NeighbourList
from fluid_isph.solver import Solver, SolverConfig, density_relaxation
from fluid_isph.tank import build_tank


def _deep_kernel_sums(P, cfg, rows):
    h = cfg.h
    nl = NeighbourList(P.x, P.y, 2.0 * h)
    w, *_ = ops.pair_kernels(P.x, P.y, nl.start, nl.nbr, h, KERNELS[cfg.kernel], 0.0)
    return ops.kernel_sum(P.vol, nl.start, nl.nbr, w, rows, kernel_value(0.0, h, cfg.kernel)), nl, w


def _deep(P, depth):
    f = P.fluid
    x, y = P.x[f], P.y[f]
    return f[(y < 0.6 * depth) & (x > 0.05) & (x < P.x[f].max() - 0.05)].astype(np.int64)


@pytest.mark.parametrize("kernel, h_ratio", [("cubic", 1.2), ("cubic", 1.3), ("wendland", 1.6)])
def test_lattice_reference_is_the_particle_sum_of_the_start_lattice(kernel, h_ratio):
    cfg = SolverConfig(dr=0.01, h_ratio=h_ratio, kernel=kernel)
    P = build_tank(0.4, 0.2, 0.01, h_ratio=h_ratio)
    rows = _deep(P, 0.2)
    n, nl, w = _deep_kernel_sums(P, cfg, rows)
    n0 = lattice_kernel_sum(0.01, cfg.h, kernel)
    assert np.max(np.abs(n[rows] / n0 - 1.0)) < 1e-12
    assert abs(n0 - 1.0) < 5e-3  # the kernel's normalisation on the lattice
    # so the relaxation adds nothing to the PPE source of a particle on the start lattice
    term = density_relaxation(P.vol, nl.start, nl.nbr, w, rows, kernel_value(0.0, cfg.h, kernel), n0, 0.05, 1000.0, 5e-4)
    assert np.max(np.abs(term)) < 1000.0 * 0.05 / 5e-4**2 * 1e-12


def _compressed_column(alpha, steps=100):
    """A resting tank whose water is squeezed to 99 % of its height, hydrostatic pressure."""
    P = build_tank(0.4, 0.2, 0.01, h_ratio=1.3)
    f = P.fluid
    P.y[f] *= 0.99
    P.p[f] = 1000.0 * 9.81 * np.maximum(0.198 - P.y[f], 0.0)
    cfg = SolverConfig(dr=0.01, dt=5e-4, h_ratio=1.3, density_relax=alpha)
    s = Solver(P, cfg)
    rows = _deep(P, 0.2)
    n0 = lattice_kernel_sum(0.01, cfg.h, "cubic")
    e0 = _deep_kernel_sums(P, cfg, rows)[0][rows].mean() / n0 - 1.0
    top0 = P.y[f].max()
    for _ in range(steps):
        s.step()
    e1 = _deep_kernel_sums(P, cfg, _deep(P, 0.2))[0][_deep(P, 0.2)].mean() / n0 - 1.0
    return e0, e1, P.y[f].max() - top0


def test_relaxation_expands_a_compressed_column_and_the_projection_alone_does_not():
    e0, e1, rise = _compressed_column(0.05)
    assert 0.009 < e0 < 0.011  # 1 % too dense to start with
    # alpha = 0.05 per step: the error would fall to 0.95^100 = 0.6 % of itself; allow the
    # surface's slower response a factor 10
    assert e1 < 0.06 * e0
    assert rise > 0.5 * 0.01 * 0.195  # the column grows back towards its lattice height
    e0_off, e1_off, rise_off = _compressed_column(0.0)
    assert e0_off == e0
    assert e1_off > 0.9 * e0  # divergence-free projection: the packing stays
    assert abs(rise_off) < 0.1 * rise


def test_surface_gradient_option_changes_the_surface_rows_only():
    """``surface_gradient="corrected"`` acts after the PPE on the free-surface rows: from the same
    state, one step with and without it solves the same pressure and gives bit-identical
    velocities everywhere except on rows flagged as free surface, as many as it reports."""
    def one_step(surface_gradient):
        P = build_tank(0.4, 0.2, 0.01, h_ratio=1.2)
        f = P.fluid
        P.vy[f] = 0.05 * np.sin(2.0 * np.pi * P.x[f] / 0.4)  # a moving surface, so the rows differ
        P.p[f] = 1000.0 * 9.81 * np.maximum(0.2 - P.y[f], 0.0)
        s = Solver(P, SolverConfig(dr=0.01, dt=5e-4, shifting=0.0, surface_gradient=surface_gradient))
        s.step()
        return P, s

    a, sa = one_step("same")
    b, sb = one_step("corrected")
    assert np.array_equal(a.p, b.p)
    assert np.array_equal(sa.is_surface, sb.is_surface)
    changed = np.flatnonzero((a.vx != b.vx) | (a.vy != b.vy))
    assert changed.size > 0 and sb.surface_corrected == changed.size and sa.surface_corrected == 0
    assert np.all(sb.is_surface[changed])
