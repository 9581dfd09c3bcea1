"""The wet/dry test of wall particles (ppe.wall_extrapolation, SolverConfig.dry_rule)."""
import numpy as np
import pytest

from fluid_isph.particles import FLUID, WALL
from fluid_isph.solver import SolverConfig

from fluid_isph import ppe

RHO, DT, G = 1000.0, 5e-4, 9.81


def _one_pair(fluid_xy, fluid_v, p_fluid=0.0):
    """A seawall particle at (0.01, 0.01) with normal (-1, 0) and one fluid neighbour."""
    x = np.array([0.01, fluid_xy[0]])
    y = np.array([0.01, fluid_xy[1]])
    vx = np.array([0.0, fluid_v[0]])
    vy = np.array([0.0, fluid_v[1]])
    kind = np.array([WALL, FLUID], np.int8)
    nx, ny = np.array([-1.0, 0.0]), np.array([0.0, 0.0])
    zero = np.zeros(2)
    start = np.array([0, 1, 2], np.int64)
    nbr = np.array([1, 0], np.int64)
    w = np.array([10.0, 10.0])
    p_prev = np.array([0.0, p_fluid])
    rows = np.array([0], np.int64)

    def sw(rule, hold=None):
        held = () if hold is None else (np.array([hold, False]),)
        s, c, _, _ = ppe.wall_extrapolation(vx, vy, x, y, p_prev, kind, nx, ny, zero, zero, -G, start, nbr, w, RHO, DT,
                                            rows, rule, *held)
        return s[0], c[0]
    return sw


def test_wall_above_the_water_is_dry_however_fast_the_fluid_comes():
    # fluid below-left of the wall particle, moving toward the wall at 0.3 m/s: the penalty alone
    # (rho (0.3 * 0.01) / dt = 6000 Pa) outweighs the hydrostatic part (-rho g 0.01 = -98 Pa)
    sw = _one_pair((0.0, 0.0), (0.3, 0.0))
    s_full, c_full = sw(False)
    assert s_full > 0.0 and c_full == pytest.approx(RHO * (-G * 0.01 + 0.3 * 0.01 / DT))
    s_hyd, c_hyd = sw(True)
    assert s_hyd == 0.0 and c_hyd == 0.0


def test_submerged_wall_is_wet_under_both_rules_with_the_same_pressure_constant():
    # fluid above the wall particle: positive hydrostatic part, the penalty still added when wet
    sw = _one_pair((0.0, 0.03), (0.3, 0.0), p_fluid=50.0)
    full, hyd = sw(False), sw(True)
    assert full[0] > 0.0 and full == hyd
    assert full[1] == pytest.approx(RHO * (G * 0.02 + 0.3 * 0.01 / DT))


def test_a_held_set_overrides_the_test_both_ways():
    # Solver.hold_wet_set: the implicit coupling's later iterates keep the first iterate's set
    dry = _one_pair((0.0, 0.0), (0.3, 0.0))  # dry by the hydrostatic rule (first test above)
    wet = _one_pair((0.0, 0.03), (0.3, 0.0), p_fluid=50.0)
    assert dry(True) == (0.0, 0.0) and dry(True, hold=True) == dry(False)  # held wet: the rule's own s, c
    assert wet(False)[0] > 0.0 and wet(False, hold=False) == (0.0, 0.0)  # held dry
    assert wet(False, hold=True) == wet(False)


def test_dry_rule_names_are_checked():
    with pytest.raises(ValueError, match=r"^dry_rule = 'wet' is not allowed; allowed: full, hydrostatic$"):
        SolverConfig(dr=0.01, dry_rule="wet").validate()
