"""The kept (Verlet) neighbour list: every pair within the kernel support, at every step."""
import numpy as np

from fluid_isph.neighbours import NeighbourList
from fluid_isph.wavetank import WaveTank, WaveTankConfig


def _pairs(nl, x, y, cut):
    i = np.repeat(np.arange(x.size), np.diff(nl.start.astype(np.int64)))
    j = nl.nbr.astype(np.int64)
    near = (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 < cut * cut
    return set(zip(i[near].tolist(), j[near].tolist()))


def test_kept_list_holds_every_pair_within_the_support():
    tank = WaveTank(WaveTankConfig(dr=0.02, dt=1e-3, H_over_h=0.5, t_end=1.0))
    s, P = tank.solver, tank.P
    h = s.cfg.h
    for _ in range(500):  # until the wave is under way
        tank.step(0.0, 0.0)
    kept = 0
    for _ in range(150):
        before = s.neighbours
        tank.step(0.0, 0.0)
        nl = s._neighbour_list()  # the list the next step starts from
        kept += nl is before
        fresh = NeighbourList(P.x, P.y, 2.0 * h * 1.001)
        assert _pairs(nl, P.x, P.y, 2.0 * h) == _pairs(fresh, P.x, P.y, 2.0 * h)
    # lists are kept over steps and rebuilt once the particles have moved half the skin
    assert 0 < kept < 150
    assert s.n_neighbour_builds > 1


def test_valid_for_is_the_half_skin_rule():
    x = np.array([0.0, 1.0, 2.0])
    y = np.zeros(3)
    nl = NeighbourList(x, y, 1.3)
    # a pair at 1.0 + 2 d stays in a list of radius 1.3 for support 1.0 while 2 d <= 0.3
    assert nl.valid_for(x + np.array([0.0, 0.15, 0.0]), y, 1.0)
    assert not nl.valid_for(x + np.array([0.0, 0.1501, 0.0]), y, 1.0)
