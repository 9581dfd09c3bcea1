"""SPH operator facts on a particle lattice: neighbour search, gradient, Laplacian, free surface."""
import numpy as np
import pytest

from fluid_isph import operators as ops
from fluid_isph.kernels import dw, kernel_value
from fluid_isph.neighbours import NeighbourList
from fluid_isph.tank import build_tank

DR = 0.01
H = 1.2 * DR


def block(nx=30, ny=20):
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * DR, (np.arange(ny) + 0.5) * DR)
    x, y = X.ravel().copy(), Y.ravel().copy()
    # distance to the block edge, to sort particles into boundary layers
    d = np.minimum.reduce([x, nx * DR - x, y, ny * DR - y])
    return x, y, np.full(x.size, DR * DR), d


def pairs(x, y):
    nl = NeighbourList(x, y, 2.2 * H)
    return nl, ops.pair_kernels(x, y, nl.start, nl.nbr, H, 0, (0.1 * H) ** 2)


def test_neighbour_list_equals_brute_force():
    x, y, _, _ = block(17, 11)
    # perturb deterministically so pairs sit at all distances
    x = x + 0.3 * DR * np.sin(7.1 * np.arange(x.size))
    y = y + 0.3 * DR * np.cos(3.7 * np.arange(x.size))
    radius = 2.2 * H
    nl = NeighbourList(x, y, radius)
    d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    for i in range(x.size):
        expect = set(np.flatnonzero(d2[i] < radius**2)) - {i}
        assert set(nl.nbr[nl.start[i]:nl.start[i + 1]].tolist()) == expect


def test_corrected_gradient_exact_for_linear_field_everywhere():
    x, y, vol, _ = block()
    nl, (w, gx, gy, f) = pairs(x, y)
    phi = 3.0 * x - 2.0 * y + 1.0
    rows = np.arange(x.size)
    ox, oy = ops.corrected_gradient(phi, x, y, vol, nl.start, nl.nbr, gx, gy, rows)
    assert np.abs(ox - 3.0).max() < 1e-9
    assert np.abs(oy + 2.0).max() < 1e-9


def test_mps_gradient_ignores_a_pressure_offset_that_eq2_turns_into_a_force():
    """On a disordered lattice Eq. 2 = difference form + 2 P_i S_i: a constant added to P (the
    hydrostatic head of deep particles) changes it by 2 c S_i. The neighbourhood-minimum form
    (gradient="mps") depends on pressure differences only, so the same offset changes nothing."""
    x, y, vol, d = block()
    x = x + 0.2 * DR * np.sin(7.1 * np.arange(x.size))
    y = y + 0.2 * DR * np.cos(3.7 * np.arange(x.size))
    nl, (w, gx, gy, f) = pairs(x, y)
    rho, c = 1000.0, 2000.0
    p = rho * (3.0 * x - 2.0 * y + 1.0)
    rows = np.flatnonzero(d > 2.2 * H)
    use = np.ones(x.size, bool)

    def grad(q, mps):
        return np.array(ops.pressure_gradient(q, vol, rho, nl.start, nl.nbr, gx, gy, rows, use,
                                              np.full(x.size, mps)))[:, rows]

    _, sx, sy = ops.position_divergence(x, y, vol, nl.start, nl.nbr, gx, gy, rows)
    shift = grad(p + c, False) - grad(p, False)
    assert np.allclose(shift, 2.0 * c / rho * np.array([sx[rows], sy[rows]]), rtol=1e-9, atol=1e-9)
    assert np.abs(shift).max() > 1.0  # the offset is a real force for Eq. 2
    assert np.allclose(grad(p + c, True), grad(p, True), rtol=0.0, atol=1e-9)


def test_eq2_gradient_of_linear_field_in_the_interior():
    """Eq. 2 is exact in the interior up to the lattice second moment B = -sum V gradW (x) r."""
    x, y, vol, d = block()
    nl, (w, gx, gy, f) = pairs(x, y)
    rho = 1000.0
    p = rho * (3.0 * x - 2.0 * y + 1.0)
    rows = np.arange(x.size)
    ox, oy = ops.pressure_gradient(p, vol, rho, nl.start, nl.nbr, gx, gy, rows, np.ones(x.size, bool),
                                   np.zeros(x.size, bool))
    inner = d > 2.2 * H
    i = np.flatnonzero(inner)[0]
    k = slice(nl.start[i], nl.start[i + 1])
    dx = x[i] - x[nl.nbr[k]]
    bxx = -(vol[nl.nbr[k]] * gx[k] * dx).sum()
    assert np.allclose(ox[inner], 3.0 * bxx, rtol=1e-9)
    assert np.allclose(oy[inner], -2.0 * bxx, rtol=1e-9)
    assert abs(bxx - 1.0) < 0.01  # lattice consistency of the cubic spline at h = 1.2 dr


def laplacian_errors(schwaiger):
    x, y, vol, d = block()
    nl, (w, gx, gy, f) = pairs(x, y)
    rows = np.arange(x.size)
    phi = x**2 + 2 * y**2 + x * y  # lap = 6
    a = ops.laplacian_weights(x, y, vol, nl.start, nl.nbr, gx, gy, f, rows, schwaiger)
    err = np.abs(ops.apply_laplacian(phi, a, nl.start, nl.nbr, rows) - 6.0) / 6.0
    layer = np.floor(d / DR + 1e-9).astype(int)  # 0: outermost layer, 1: next, ...
    return {k: err[layer == k].max() for k in range(4)}


def test_schwaiger_laplacian_beats_plain_near_boundaries():
    plain = laplacian_errors(False)
    corr = laplacian_errors(True)
    # interior: the corrected form is exact for quadratics, Eq. 4 has the lattice error
    assert corr[3] < 1e-10 and 1e-3 < plain[3] < 0.03
    # second layer from the free edge: Eq. 4 is off by O(1), Schwaiger by about 1 %
    assert plain[1] > 1.0 and corr[1] < 0.02
    # outermost layer (including corners): at least an order of magnitude better
    assert corr[0] < plain[0] / 10


@pytest.mark.parametrize("h_ratio", [1.2, 1.3])
def test_free_surface_flags_exactly_the_top_layer(h_ratio):
    depth = 0.1
    P = build_tank(0.2, depth, DR, h_ratio=h_ratio)
    h = h_ratio * DR
    nl = NeighbourList(P.x, P.y, 2.2 * h)
    w, gx, gy, f = ops.pair_kernels(P.x, P.y, nl.start, nl.nbr, h, 0, (0.1 * h) ** 2)
    fr = P.fluid.astype(np.int64)
    div_r, sx, sy = ops.position_divergence(P.x, P.y, P.vol, nl.start, nl.nbr, gx, gy, fr)
    surf = ops.free_surface(div_r, sx, sy, h, fr)
    top = P.y[fr] > depth - DR
    assert np.array_equal(surf[fr], top)
    # Eq. 13 itself: about 2 in the bulk, well under 1.5 on the top layer away from walls
    bulk = (P.y[fr] < depth - 3 * DR)
    assert np.all(np.abs(div_r[fr][bulk] - 2.0) < 0.03)
    assert np.all(div_r[fr][top & (P.x[fr] > 3 * DR) & (P.x[fr] < 0.2 - 3 * DR)] < 1.35)


def test_free_surface_ignores_an_over_dense_lopsided_clump():
    """A clump (a block of particles at half spacing inside the bulk) has a lopsided kernel
    sum at its edge (|S| h > 0.3) but is over-dense (div r > 2): it is not a free surface.
    Flagging it (p = 0) let such clumps collapse in front of the seawall."""
    depth = 0.1
    P = build_tank(0.2, depth, DR, h_ratio=1.2)
    fr = P.fluid.astype(np.int64)
    x, y = P.x.copy(), P.y.copy()
    # squeeze the particles of a 6 x 6 patch in the middle of the bulk to half spacing
    cx, cy = 0.1, 0.045
    patch = fr[(np.abs(x[fr] - cx) < 3 * DR) & (np.abs(y[fr] - cy) < 3 * DR)]
    x[patch] = cx + 0.5 * (x[patch] - cx)
    y[patch] = cy + 0.5 * (y[patch] - cy)
    h = 1.2 * DR
    nl = NeighbourList(x, y, 2.2 * h)
    w, gx, gy, f = ops.pair_kernels(x, y, nl.start, nl.nbr, h, 0, (0.1 * h) ** 2)
    div_r, sx, sy = ops.position_divergence(x, y, P.vol, nl.start, nl.nbr, gx, gy, fr)
    lopsided = patch[np.hypot(sx[patch], sy[patch]) * h > 0.3]
    assert lopsided.size >= 8 and np.all(div_r[lopsided] > 2.0)
    surf = ops.free_surface(div_r, sx, sy, h, fr)
    assert not surf[patch].any()
    # away from the squeezed patch and the gap it leaves around it, only the top layer
    far = (np.abs(x[fr] - cx) > 6 * DR) | (np.abs(y[fr] - cy) > 6 * DR)
    assert np.array_equal(surf[fr][far], (y[fr] > depth - DR)[far])


def test_shifting_moves_particles_toward_voids_and_along_the_surface():
    x, y, vol, d = block(12, 12)
    # a hole: drop one interior particle; its neighbours must drift into it
    hole = np.argmin((x - 0.055) ** 2 + (y - 0.055) ** 2)
    keep = np.arange(x.size) != hole
    xh, yh, vh = x[keep], y[keep], vol[keep]
    nl, (w, gx, gy, f) = pairs(xh, yh)
    rows = np.arange(xh.size)
    _, sx, sy = ops.position_divergence(xh, yh, vh, nl.start, nl.nbr, gx, gy, rows)
    v = np.full(xh.size, 0.1)
    none = np.zeros(xh.size, bool)
    dx, dy = ops.shifting(sx, sy, v, np.zeros_like(v), none, rows, 2.0, H, 1e-3, 1.0)
    right = np.argmin((xh - 0.065) ** 2 + (yh - 0.055) ** 2)
    above = np.argmin((xh - 0.055) ** 2 + (yh - 0.065) ** 2)
    assert dx[right] < 0 and abs(dy[right]) < 1e-15  # toward the hole, by symmetry straight
    assert dy[above] < 0 and abs(dx[above]) < 1e-15
    # D = A h |v| dt: the shift is exactly -D S
    assert dx[right] == pytest.approx(-2.0 * H * 0.1 * 1e-3 * sx[right], rel=1e-12)
    # no velocity, no shift
    zx, zy = ops.shifting(sx, sy, 0 * v, 0 * v, none, rows, 2.0, H, 1e-3, 1.0)
    assert not zx.any() and not zy.any()
    # with a speed floor U, D = A h max(|v|, U) dt: slow particles shift as if they moved at U,
    # fast ones as before
    fx, _ = ops.shifting(sx, sy, 0 * v, 0 * v, none, rows, 2.0, H, 1e-3, 1.0, 0.05)
    assert fx[right] == pytest.approx(-2.0 * H * 0.05 * 1e-3 * sx[right], rel=1e-12)
    gx_, gy_ = ops.shifting(sx, sy, v, 0 * v, none, rows, 2.0, H, 1e-3, 1.0, 0.05)
    assert np.array_equal(gx_, dx) and np.array_equal(gy_, dy)
    # free-surface particles move only along the surface: the shift is normal to S
    top = yh > 0.11
    sx2, sy2 = ops.shifting(sx, sy, v, 0 * v, top, rows, 2.0, H, 1e-3, 1.0)
    assert np.allclose((sx2 * sx + sy2 * sy)[top], 0.0, atol=1e-18)
    # the cap bounds every shift
    cx, cy = ops.shifting(sx, sy, 1e3 * v, 0 * v, none, rows, 2.0, H, 1e-3, 1e-4)
    assert np.hypot(cx, cy).max() <= 1e-4 * (1 + 1e-12)


def _shift_top_row_pair(r_coeff, gap, iterations):
    """Shift a block whose top row (flagged free surface) holds a pair ``gap`` dr apart,
    ``iterations`` times with fresh pairs each time; returns the pair's final distance [dr]."""
    x, y, vol, _ = block(20, 10)
    top = np.flatnonzero(y > 9 * DR)
    a, b = top[9], top[10]
    mid = 0.5 * (x[a] + x[b])
    x[a], x[b] = mid - 0.5 * gap * DR, mid + 0.5 * gap * DR
    w_dr = kernel_value(DR, H, "cubic")
    rows = np.flatnonzero((x > 3 * DR) & (x < 17 * DR) & (y > 3 * DR))
    surf = np.zeros(x.size, bool)
    surf[top] = True
    v = np.ones(x.size)
    for _ in range(iterations):
        nl = NeighbourList(x, y, 2.2 * H)
        st, nb, w, gx, gy, _ = ops.support_pairs(x, y, nl.start, nl.nbr, H, 0, (0.1 * H) ** 2)
        _, sx, sy = ops.position_divergence(x, y, vol, st, nb, gx, gy, rows)
        cx, cy = ops.anticlump_gradient(vol, st, nb, w, gx, gy, rows, w_dr, r_coeff)
        dx, dy = ops.shifting(sx, sy, v, 0 * v, surf, rows, 2.0, H, 1e-3, 0.1 * DR, 0.0, (cx, cy))
        x += dx
        y += dy
    return float(np.hypot(x[b] - x[a], y[b] - y[a]) / DR)


def test_anticlump_gradient_is_the_weighted_kernel_gradient_sum():
    """R = 0 gives S_i of position_divergence bit for bit; for a lone pair the sum is
    V (1 + R (W(r)/W(dr))^4) grad W(r)."""
    x, y, vol, _ = block(12, 8)
    x = x + 0.2 * DR * np.sin(7.1 * np.arange(x.size))
    nl = NeighbourList(x, y, 2.2 * H)
    st, nb, w, gx, gy, _ = ops.support_pairs(x, y, nl.start, nl.nbr, H, 0, (0.1 * H) ** 2)
    rows = np.arange(x.size)
    _, sx, sy = ops.position_divergence(x, y, vol, st, nb, gx, gy, rows)
    w_dr = kernel_value(DR, H, "cubic")
    cx, cy = ops.anticlump_gradient(vol, st, nb, w, gx, gy, rows, w_dr, 0.0)
    assert np.array_equal(cx, sx) and np.array_equal(cy, sy)
    r = 0.3 * DR
    px, py, pv = np.array([0.0, r]), np.array([0.0, 0.0]), np.full(2, DR * DR)
    nl = NeighbourList(px, py, 2.2 * H)
    st, nb, w, gx, gy, _ = ops.support_pairs(px, py, nl.start, nl.nbr, H, 0, (0.1 * H) ** 2)
    cx, _ = ops.anticlump_gradient(pv, st, nb, w, gx, gy, np.arange(2), w_dr, 0.2)
    q = kernel_value(r, H, "cubic") / w_dr
    assert cx[0] == pytest.approx(DR * DR * (1 + 0.2 * q**4) * gx[st[0]], rel=1e-14)
    assert cx[0] > 0  # i's concentration rises toward j, so -D grad C pushes i away from it


@pytest.mark.parametrize("gap", [0.2, 0.4, 0.6])
def test_anticlump_shifting_opens_a_pair_in_the_surface_row(gap):
    """On a surface particle S_i is the normal itself, so the along-the-surface shift of the
    plain sum is zero and a pair that the flow packed together stays packed (session 19: the
    wave's top row ended in pairs 0.02-0.05 dr apart). The anti-clumping weight gives the
    pair a tangential push that opens it to nearly the lattice spacing."""
    assert _shift_top_row_pair(0.0, gap, 50) == pytest.approx(gap, abs=1e-12)
    assert _shift_top_row_pair(0.2, gap, 200) > 0.9


def _shift_correction_block():
    x, y, vol, _ = block(16, 12)
    # a disordered block, cut supports at every edge
    x = x + 0.2 * DR * np.sin(5.3 * np.arange(x.size))
    y = y + 0.2 * DR * np.cos(2.9 * np.arange(x.size))
    nl, (w, gx, gy, f) = pairs(x, y)
    rows = np.arange(x.size)
    # shifts of up to 0.1 dr in every direction (the solver's cap), none on every fifth particle
    dx = 0.1 * DR * np.sin(1.7 * rows)
    dy = 0.1 * DR * np.cos(4.1 * rows)
    dx[::5] = 0.0
    dy[::5] = 0.0
    return x, y, vol, nl, gx, gy, f, rows, dx, dy


def test_shift_velocity_correction_is_exact_for_a_linear_flow():
    """v_i + (d_i . grad) v_i = v(r_i + d_i) for a linear field, at the edges too (corrected
    gradient); an unshifted particle keeps its velocity bit for bit."""
    x, y, vol, nl, gx, gy, f, rows, dx, dy = _shift_correction_block()
    vx = 0.3 + 2.0 * x - 1.5 * y
    vy = -0.2 + 0.7 * x + 4.0 * y
    ox, oy = ops.shift_velocity_correction(vx, vy, x, y, vol, nl.start, nl.nbr, gx, gy, f, rows, dx, dy)
    xs, ys = x + dx, y + dy
    assert np.abs(ox - (0.3 + 2.0 * xs - 1.5 * ys)).max() < 1e-10
    assert np.abs(oy - (-0.2 + 0.7 * xs + 4.0 * ys)).max() < 1e-10
    assert np.array_equal(ox[::5], vx[::5]) and np.array_equal(oy[::5], vy[::5])
    # only the listed rows are corrected
    part = rows[rows % 2 == 1]
    px, _ = ops.shift_velocity_correction(vx, vy, x, y, vol, nl.start, nl.nbr, gx, gy, f, part, dx, dy)
    assert np.array_equal(px[part], ox[part]) and np.array_equal(px[rows % 2 == 0], vx[rows % 2 == 0])


def test_shift_velocity_correction_error_falls_with_resolution():
    """For a curved flow what the correction leaves is the gradient's error times the shift: a
    tenth of the uncorrected error v(r_i) - v(r_i + d_i) for a flow of wavelength 16 dr, and
    falling by more than 2.5 (measured 3.2) relative to it when the wavelength doubles; the
    uncorrected error does not depend on the resolution that way."""
    x, y, vol, nl, gx, gy, f, rows, dx, dy = _shift_correction_block()
    inner = rows[(x > 3 * DR) & (x < 13 * DR) & (y > 3 * DR) & (y < 9 * DR) & (np.hypot(dx, dy) > 0)]
    ratio = []
    for wavelength in (16 * DR, 32 * DR):
        k = 2.0 * np.pi / wavelength

        def field(px, py):
            return np.sin(k * px) * np.cos(k * py), 0.5 * np.cos(k * px + 0.3) * np.sin(k * py)

        vx, vy = field(x, y)
        ox, oy = ops.shift_velocity_correction(vx, vy, x, y, vol, nl.start, nl.nbr, gx, gy, f, rows, dx, dy)
        ex, ey = field(x + dx, y + dy)
        ratio.append(np.hypot(ox - ex, oy - ey)[inner].max() / np.hypot(vx - ex, vy - ey)[inner].max())
    assert ratio[0] < 0.12
    assert ratio[0] / ratio[1] > 2.5


def test_wall_guard_returns_particles_that_crossed_a_face():
    P = build_tank(0.2, 0.1, DR, h_ratio=1.2)
    fr = P.fluid.astype(np.int64)
    i = fr[np.argmin((P.x[fr] - 0.105) ** 2 + (P.y[fr] - 0.005) ** 2)]  # bottom row, mid tank
    j = fr[np.argmin((P.x[fr] - 0.055) ** 2 + (P.y[fr] - 0.005) ** 2)]
    P.y[i] = -0.3 * DR  # just through the floor face y = 0
    P.vy[i] = -0.5
    P.vx[i] = 0.2
    y_j = P.y[j]
    nl = NeighbourList(P.x, P.y, 2.2 * H)
    hits = ops.wall_guard(P.x, P.y, P.vx, P.vy, P.kind, P.nx, P.ny, P.face, nl.start, nl.nbr, fr, 1.5 * DR)
    assert hits == 1
    assert abs(P.y[i]) < 1e-15 and P.vy[i] == 0.0 and P.vx[i] == 0.2  # on the face, slip kept
    assert P.y[j] == y_j
    # far behind a face (e.g. overtopped water) is not pulled back
    P.y[i] = -2.0 * DR
    nl = NeighbourList(P.x, P.y, 2.2 * H)
    assert ops.wall_guard(P.x, P.y, P.vx, P.vy, P.kind, P.nx, P.ny, P.face, nl.start, nl.nbr, fr, 1.5 * DR) == 0
    assert P.y[i] == -2.0 * DR


def test_surface_gradient_is_exact_for_hydrostatic_pressure_on_a_cut_support():
    """On the top rows of a block (a support cut by the free surface) Eq. 2 misreads the
    hydrostatic gradient badly, while ``surface_gradient`` gives it exactly: the surface
    particle then feels -g + g = 0 at rest, with no help from the pressure below it."""
    x, y, vol, _ = block()
    nl, (w, gx, gy, f) = pairs(x, y)
    rho, g = 1000.0, 9.81
    top = y.max() + 0.5 * DR
    p = rho * g * (top - y)
    rows = np.flatnonzero(y > y.max() - 1.5 * DR)[2:-2]  # the top two rows, away from the side edges
    use = np.ones(x.size, bool)
    ex, ey = ops.pressure_gradient(p, vol, rho, nl.start, nl.nbr, gx, gy, rows, use, np.zeros(x.size, bool))
    assert np.abs(ey[rows] + g).max() > 0.1 * g  # Eq. 2 is wrong by more than 10 % of g here
    ox, oy = ex.copy(), ey.copy()
    n = ops.surface_gradient(p / rho, x, y, vol, nl.start, nl.nbr, gx, gy, rows, use, 0.25, ox, oy)
    assert n == rows.size
    assert np.abs(oy[rows] + g).max() < 1e-9 * g
    assert np.abs(ox[rows]).max() < 1e-9 * g
    others = np.setdiff1d(np.arange(x.size), rows)
    assert np.array_equal(ox[others], ex[others]) and np.array_equal(oy[others], ey[others])


def test_surface_gradient_leaves_a_splash_particle_to_the_fallback():
    """A particle above the block with a single neighbour in reach has a rank-1 moment matrix:
    it keeps the values passed in, bit for bit, and is not counted; the flat surface below it is."""
    x, y, vol, _ = block(12, 6)
    x = np.append(x, x[-6])
    y = np.append(y, y.max() + 1.9 * DR)
    vol = np.append(vol, DR * DR)
    nl, (w, gx, gy, f) = pairs(x, y)
    lone = x.size - 1
    assert nl.start[lone + 1] - nl.start[lone] <= 3
    p = 1000.0 * 9.81 * (y.max() - y)
    ox = np.full(x.size, 7.0)
    oy = np.full(x.size, -3.0)
    surface_row = np.flatnonzero(np.isclose(y, (6 - 0.5) * DR))[5]
    n = ops.surface_gradient(p / 1000.0, x, y, vol, nl.start, nl.nbr, gx, gy, np.array([lone, surface_row]),
                             np.ones(x.size, bool), 0.25, ox, oy)
    assert n == 1
    assert ox[lone] == 7.0 and oy[lone] == -3.0
    assert oy[surface_row] != -3.0


def test_surface_gradient_leaves_out_the_particles_not_in_use():
    """Dry wall particles stand for air: a layer of them above the surface, at p = 0 and not in
    ``use``, changes neither the sum nor the moment matrix, so the hydrostatic gradient stays exact
    (with them counted, the same rows would read the air's p = 0 as water)."""
    x, y, vol, _ = block()
    top = y.max() + 0.5 * DR
    rows = np.flatnonzero(y > y.max() - 1.5 * DR)[2:-2]
    n_fluid = x.size
    ax, ay = (np.arange(30) + 0.5) * DR, np.full(30, top + 0.5 * DR)
    x, y = np.concatenate([x, ax, ax]), np.concatenate([y, ay, ay + DR])
    vol = np.full(x.size, DR * DR)
    nl, (w, gx, gy, f) = pairs(x, y)
    g = 9.81
    phi = np.where(np.arange(x.size) < n_fluid, g * (top - y), 0.0)
    use = np.arange(x.size) < n_fluid
    ox, oy = np.zeros(x.size), np.zeros(x.size)
    assert ops.surface_gradient(phi, x, y, vol, nl.start, nl.nbr, gx, gy, rows, use, 0.25, ox, oy) == rows.size
    assert np.abs(oy[rows] + g).max() < 1e-9 * g
    counted = np.zeros(x.size), np.zeros(x.size)
    ops.surface_gradient(phi, x, y, vol, nl.start, nl.nbr, gx, gy, rows, np.ones(x.size, bool), 0.25, *counted)
    assert np.abs(counted[1][rows] + g).max() > 0.1 * g


def test_viscous_term_is_eq3_over_the_support_only():
    """Eq. 3 on a disordered cloud through a list with a wide skin (about half its pairs lie
    beyond 2h) and one coincident pair: the sum over 0 < r < 2h of a dense all-pairs
    evaluation. The skin's pairs and r = 0 must add nothing; the pairs inside all count."""
    x, y, vol, _ = block(14, 10)
    k = np.arange(x.size)
    x = x + 0.3 * DR * np.sin(7.1 * k)
    y = y + 0.3 * DR * np.cos(3.7 * k)
    x[5], y[5] = x[6], y[6]
    vx, vy = np.sin(40.0 * y) + 0.1 * k, np.cos(30.0 * x) - 0.05 * k
    nu, eta2 = 1e-6, (0.1 * H) ** 2
    nl = NeighbourList(x, y, 2.6 * H)
    rows = np.arange(x.size)
    ax, ay = ops.viscous_term(x, y, vx, vy, vol, nu, nl.start, nl.nbr, H, 0, eta2, rows)
    dx, dy = x[:, None] - x[None, :], y[:, None] - y[None, :]
    r = np.hypot(dx, dy)
    inside = (r > 0.0) & (r < 2 * H)
    c = np.where(inside, 2.0 * nu * vol[None, :] * dw(r, H, "cubic") * r / (r * r + eta2), 0.0)
    ex = (c * (vx[:, None] - vx[None, :])).sum(axis=1)
    ey = (c * (vy[:, None] - vy[None, :])).sum(axis=1)
    assert 0.3 < 1.0 - inside.sum() / nl.nbr.size < 0.7
    assert np.allclose(ax, ex, rtol=1e-12, atol=1e-12 * np.abs(ex).max())
    assert np.allclose(ay, ey, rtol=1e-12, atol=1e-12 * np.abs(ey).max())


def _one_step_positions(dt, **cfg):
    """Fluid positions after one solver step of a small tank set moving (a swirl and a
    disordered lattice, so the shifting has work)."""
    from fluid_isph.particles import FLUID
    from fluid_isph.solver import Solver, SolverConfig

    dr = 0.02
    P = build_tank(0.6, 0.3, dr, wall_height=0.4, h_ratio=1.2)
    f = np.flatnonzero(P.kind == FLUID)
    k = np.arange(f.size)
    P.x[f] += 0.15 * dr * np.sin(7.1 * k)
    P.y[f] += 0.15 * dr * np.cos(3.7 * k)
    P.vx[f] = 0.3 * np.sin(np.pi * P.y[f] / 0.3)
    P.vy[f] = -0.2 * np.sin(np.pi * P.x[f] / 0.6)
    P.p[f] = 1000.0 * 9.81 * (0.3 - P.y[f])
    s = Solver(P, SolverConfig(dr=dr, dt=dt, h_ratio=1.2, solver="direct", **cfg))
    s.step()
    return P.x[f].copy(), P.y[f].copy(), dr


def test_shifting_reference_step_scales_a_longer_steps_shift_by_the_root_of_the_ratio():
    """shifting_dt_ref: a step up to the reference is the plain scheme bit for bit; a step four
    times the reference shifts by sqrt(1/4) = 1/2 of the plain shift (D = A h |v| sqrt(dt dt_ref)),
    the rest of the step unchanged."""
    from fluid_isph.solver import shifting_step

    dt = 2e-3
    assert shifting_step(dt, 0.0) == dt and shifting_step(dt, dt) == dt and shifting_step(dt, 4 * dt) == dt
    assert shifting_step(dt, dt / 4) == dt / 2 and shifting_step(9e-4, 1e-4) == pytest.approx(3e-4, rel=1e-15)
    x0, y0, dr = _one_step_positions(dt, shifting=0.0)
    x1, y1, _ = _one_step_positions(dt)
    x2, y2, _ = _one_step_positions(dt, shifting_dt_ref=dt / 4)
    x3, y3, _ = _one_step_positions(dt, shifting_dt_ref=2 * dt)
    assert np.array_equal(x3, x1) and np.array_equal(y3, y1)
    sx, sy = x1 - x0, y1 - y0
    size = np.hypot(sx, sy)
    moved = (size > 1e-4 * dr) & (size < 0.099 * dr)  # shifted, and not at the 0.1 dr cap
    assert moved.sum() > 50
    assert np.allclose(x2[moved] - x0[moved], 0.5 * sx[moved], rtol=0, atol=1e-12 * dr)
    assert np.allclose(y2[moved] - y0[moved], 0.5 * sy[moved], rtol=0, atol=1e-12 * dr)
    assert np.abs(x2 - x0).max() > 1e-4 * dr
