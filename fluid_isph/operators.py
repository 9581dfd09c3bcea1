"""SPH operators of Liang et al. (2017) over a shared CSR neighbour list.

All functions take flat arrays; ``start``/``nbr`` is the neighbour list, and the
per-pair arrays (``gx``, ``gy``, ``f``, ``w``) come from :func:`pair_kernels` (or, with the
pairs outside the support dropped, :func:`support_pairs`, as the solver does) so the
kernel is evaluated once per pair and step. Volumes V_j = m_j / rho_0 (incompressible).
"""
import numba as nb
import numpy as np

from .kernels import kernel_dw, kernel_w

DIV_R_BULK = 2.0  # div r in the 2-D bulk (Eq. 13)


@nb.njit(cache=True, inline="always")
def _pair(dx, dy, r2, r, h, kernel, eta2):
    """W_ij, grad_i W_ij and f_ij of one pair at distance r (0 < r < 2h)."""
    d = kernel_dw(r, h, kernel) / r
    return kernel_w(r, h, kernel), d * dx, d * dy, d * r2 / (r2 + eta2)


@nb.njit(cache=True, inline="always")
def _in_support(r2, lim, lim2):
    """0 < r < lim, the test pair_kernels makes on r itself (the one on r^2 first: at the
    boundary the root may round to lim), without a branch."""
    return (r2 > 0.0) & (r2 < lim2) & (np.sqrt(r2) < lim)


@nb.njit(cache=True, parallel=True)
def pair_kernels(x, y, start, nbr, h, kernel, eta2):
    """Per-pair W_ij, grad_i W_ij (gx, gy) and f_ij = r_ij . grad_i W_ij / (r_ij^2 + eta^2)."""
    npair = nbr.size
    w = np.zeros(npair)
    gx = np.zeros(npair)
    gy = np.zeros(npair)
    f = np.zeros(npair)
    for i in nb.prange(x.size):
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            if r < 2.0 * h and r > 0.0:
                w[k], gx[k], gy[k], f[k] = _pair(dx, dy, r2, r, h, kernel, eta2)
    return w, gx, gy, f


@nb.njit(cache=True, parallel=True)
def support_pairs(x, y, start, nbr, h, kernel, eta2):
    """The pairs of a neighbour list that lie inside the kernel support (0 < r < 2h), in the
    list's order, with their W_ij, grad_i W_ij and f_ij: (start, nbr, w, gx, gy, f).

    The list is built with a skin so that it still holds every pair after the predictor;
    the skin's pairs carry W = 0 and were a quarter of the pairs every later operator of
    the step and the PPE assembly looped over."""
    n = x.size
    cnt = np.zeros(n + 1, np.int64)
    lim = 2.0 * h
    lim2 = lim * lim
    # the slots of the pairs inside, packed at the front of each particle's own candidate
    # range: written always and kept by advancing c, a branch on the test mispredicted once
    # the lattice had moved (docs/benchmarks.md, session 22)
    keep = np.empty(nbr.size, np.uint32)
    for i in nb.prange(n):
        c = start[i]
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            r2 = dx * dx + dy * dy
            keep[c] = k
            c += _in_support(r2, lim, lim2)
        cnt[i + 1] = c - start[i]
    st = np.cumsum(cnt).astype(np.uint32)
    m = st[n]
    nb2 = np.empty(m, np.uint32)
    w = np.empty(m)
    gx = np.empty(m)
    gy = np.empty(m)
    f = np.empty(m)
    for i in nb.prange(n):
        q = start[i]
        for p in range(st[i], st[i + 1]):
            k = keep[q]
            q += 1
            j = nbr[k]
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            r2 = dx * dx + dy * dy
            nb2[p] = j
            w[p], gx[p], gy[p], f[p] = _pair(dx, dy, r2, np.sqrt(r2), h, kernel, eta2)
    return st, nb2, w, gx, gy, f


@nb.njit(cache=True, parallel=True)
def position_divergence(x, y, vol, start, nbr, gx, gy, rows):
    """Eq. 13, div r_i = - sum_j V_j r_ij . grad_i W_ij (about 2 in the 2-D bulk).

    Also returns S_i = sum_j V_j grad_i W_ij (components), the kernel-gradient sum that
    vanishes under full support and points into the fluid where the support is cut
    (the normal estimate of Marrone et al. 2010), for the free-surface test.
    """
    out = np.zeros(x.size)
    sx = np.zeros(x.size)
    sy = np.zeros(x.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        s = 0.0
        s0 = 0.0
        s1 = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            s -= vol[j] * ((x[i] - x[j]) * gx[k] + (y[i] - y[j]) * gy[k])
            s0 += vol[j] * gx[k]
            s1 += vol[j] * gy[k]
        out[i] = s
        sx[i] = s0
        sy[i] = s1
    return out, sx, sy


@nb.njit(cache=True, parallel=True)
def kernel_sum(vol, start, nbr, w, rows, w0):
    """Particle number density sum_j V_j W_ij including the particle itself (W(0) = w0)."""
    out = np.zeros(vol.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        s = vol[i] * w0
        for k in range(start[i], start[i + 1]):
            s += vol[nbr[k]] * w[k]
        out[i] = s
    return out


@nb.njit(cache=True, parallel=True)
def wall_guard(x, y, vx, vy, kind, nx, ny, face, start, nbr, rows, reach):
    """Kinematic no-penetration at wall faces (not in the paper; a safety net for large steps).

    For fluid particle i and each wall neighbour w with a normal, s = (r_i - r_w) . n_w - face_w
    is i's distance in front of w's solid face. A particle that has just crossed it
    (-reach < s < 0) is put back on the face and loses its normal velocity into the wall
    relative to w. Particles far behind a face (overtopping) are left alone. Returns the
    number of corrected particles; in place."""
    hits = np.zeros(rows.size, np.int64)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        for k in range(start[i], start[i + 1]):
            w = nbr[k]
            if kind[w] == 0 or (nx[w] == 0.0 and ny[w] == 0.0):
                continue
            s = (x[i] - x[w]) * nx[w] + (y[i] - y[w]) * ny[w] - face[w]
            if -reach < s < 0.0:
                x[i] -= s * nx[w]
                y[i] -= s * ny[w]
                vn = (vx[i] - vx[w]) * nx[w] + (vy[i] - vy[w]) * ny[w]
                if vn < 0.0:
                    vx[i] -= vn * nx[w]
                    vy[i] -= vn * ny[w]
                hits[ii] = 1
    return hits.sum()


@nb.njit(cache=True, parallel=True)
def near_surface(surf, start, nbr, rows):
    """Free-surface particles and every particle with a free-surface neighbour."""
    out = surf.copy()
    for ii in nb.prange(rows.size):
        i = rows[ii]
        if not surf[i]:
            for k in range(start[i], start[i + 1]):
                if surf[nbr[k]]:
                    out[i] = True
                    break
    return out


def shifting(sx, sy, vx, vy, surf, rows, coeff, h, dt, cap, vfloor=0.0, grad_c=None):
    """Fickian particle shifting (Lind et al. 2012, with D = A h |v| dt of Skillen et al. 2013):
    dr_i = -D grad C_i, grad C_i = sum_j V_j grad_i W_ij = S_i (pointing to where particles
    are denser, so particles drift toward voids). Particles flagged in ``surf`` (the free
    surface and its first neighbours, :func:`near_surface`) shift only along the surface: the
    normal part of S there is the surface itself, not a concentration error. As S is also the
    normal estimate, the plain shift -D S has no part along the surface, so these particles do
    not shift at all (``grad_c`` from :func:`anticlump_gradient` gives them one). Each shift
    is capped at ``cap``. With a speed floor ``vfloor`` > 0, D = A h max(|v|, vfloor) dt: the
    distribution is kept regular also where the fluid is slow (a standing wave's |v| makes
    A h |v| dt too small to undo the disorder the consistent gradient lets grow, docs/validation.md,
    session 6; the floor plays the part of Xu et al.'s (2009) global U_max).
    Not in the paper: it keeps the particle distribution regular where the flow stretches it
    (the wave's tail), which the pure Lagrangian update does not.
    ``grad_c``: (cx, cy), a concentration gradient to shift by instead of S (the surface normal
    stays S's), e.g. :func:`anticlump_gradient`'s."""
    cx, cy = (sx, sy) if grad_c is None else grad_c
    return _shift(cx, cy, sx, sy, vx, vy, surf, rows, coeff, h, dt, cap, vfloor)


@nb.njit(cache=True, parallel=True)
def _shift(cx, cy, sx, sy, vx, vy, surf, rows, coeff, h, dt, cap, vfloor):
    """:func:`shifting`'s loop: shift by -D (cx, cy), the surface normal from (sx, sy)."""
    dx = np.zeros(sx.size)
    dy = np.zeros(sx.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        d = coeff * h * max(np.sqrt(vx[i] * vx[i] + vy[i] * vy[i]), vfloor) * dt
        ux = -d * cx[i]
        uy = -d * cy[i]
        if surf[i]:
            sn = np.sqrt(sx[i] * sx[i] + sy[i] * sy[i])
            if sn > 0.0:
                nx = sx[i] / sn
                ny = sy[i] / sn
                dot = ux * nx + uy * ny
                ux -= dot * nx
                uy -= dot * ny
        m = np.sqrt(ux * ux + uy * uy)
        if m > cap:
            ux *= cap / m
            uy *= cap / m
        dx[i] = ux
        dy[i] = uy
    return dx, dy


@nb.njit(cache=True, parallel=True)
def anticlump_gradient(vol, start, nbr, w, gx, gy, rows, w_dr, r_coeff):
    """Concentration gradient of the shifting with the anti-clumping term of Lind et al. (2012),
    after Monaghan's (2000) tensile correction: sum_j V_j (1 + R (W_ij / W(dr))^4) grad_i W_ij.

    Not in the paper. grad W of a smooth kernel falls to zero as r -> 0, so the plain sum S_i
    holds a pair closer than the kernel's inflection point (about 0.8 dr at h = 1.2 dr) together
    instead of apart; the weight, 1 + R 2.47^4 = 1 + 37 R at r = 0 for the cubic spline with
    h = 1.22 dr, keeps a closing pair's repulsion growing. On the free surface, whose particles
    carry no pressure to keep them apart and shift only along the surface, the wave's strain
    packed the top row into pairs 0.02-0.05 dr apart (docs/validation.md, session 19). The
    surface shift this gives costs the wave energy (2.5 times the loss without it, same session),
    so it is off by default."""
    ox = np.zeros(vol.size)
    oy = np.zeros(vol.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        a = 0.0
        b = 0.0
        for k in range(start[i], start[i + 1]):
            q = w[k] / w_dr
            c = vol[nbr[k]] * (1.0 + r_coeff * (q * q) * (q * q))
            a += c * gx[k]
            b += c * gy[k]
        ox[i] = a
        oy[i] = b
    return ox, oy


@nb.njit(cache=True, parallel=True)
def shift_velocity_correction(vx, vy, x, y, vol, start, nbr, gx, gy, f, rows, dx, dy):
    """Velocity of a shifted particle at its new position, v_i + (dr_i . grad) v_i (the Taylor
    correction of Xu et al. 2009 and Lind et al. 2012), with the corrected gradient of
    :func:`corrected_gradient` (exact for linear fields). Not in the paper: without it a shift
    carries the particle's old velocity to a place where the flow is different, which smears
    the velocity field like a diffusion (docs/validation.md, session 14). Returns the new
    (vx, vy) of ``rows``; other entries are copies of the inputs. The neighbours' velocities
    are the ones passed in (the solver gives wall particles the fluid's extrapolation, so that
    a free-slip wall adds no shear); the solver passes the step's pairs, whose kernel gradients
    are those at the predicted positions."""
    ox = vx.copy()
    oy = vy.copy()
    for ii in nb.prange(rows.size):
        i = rows[ii]
        if dx[i] == 0.0 and dy[i] == 0.0:
            continue
        b00, b01, b10, b11, _, _, _, _ = _moments(i, x, y, vol, start, nbr, gx, gy, f)
        det = b00 * b11 - b01 * b10
        if abs(det) <= 1e-12:
            continue
        ax = 0.0
        ay = 0.0
        bx = 0.0
        by = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            du = vol[j] * (vx[j] - vx[i])
            dv = vol[j] * (vy[j] - vy[i])
            ax += du * gx[k]
            ay += du * gy[k]
            bx += dv * gx[k]
            by += dv * gy[k]
        # L (sum) with L = B^-1: the corrected gradients of vx and vy
        uxx = (b11 * ax - b01 * ay) / det
        uxy = (-b10 * ax + b00 * ay) / det
        vyx = (b11 * bx - b01 * by) / det
        vyy = (-b10 * bx + b00 * by) / det
        ox[i] = vx[i] + dx[i] * uxx + dy[i] * uxy
        oy[i] = vy[i] + dx[i] * vyx + dy[i] * vyy
    return ox, oy


def free_surface(div_r, sx, sy, h, rows, threshold=1.5, normal_threshold=0.3):
    """Free-surface flags: div r < threshold (Eq. 13, 1.5 as in the paper) or a cut kernel
    support |S_i| h > normal_threshold with div r below its bulk value 2. The second test
    catches particles at a wall corner, where wall particles above the water lift div r over
    the threshold. It is not applied to over-dense particles (div r >= 2): a lopsided clump is
    not a surface, and giving it p = 0 takes away the pressure that would spread it, so it
    collapses further (seen in front of the seawall after the runup at dr = 0.008)."""
    surf = np.zeros(div_r.size, np.bool_)
    snorm = np.hypot(sx[rows], sy[rows])
    d = div_r[rows]
    surf[rows] = (d < threshold) | ((snorm * h > normal_threshold) & (d < DIV_R_BULK))
    return surf


@nb.njit(cache=True, parallel=True)
def velocity_divergence(vx, vy, vol, start, nbr, gx, gy, rows):
    """Eq. 12, div v_i = sum_j V_j (v_j - v_i) . grad_i W_ij."""
    out = np.zeros(vx.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        s = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            s += vol[j] * ((vx[j] - vx[i]) * gx[k] + (vy[j] - vy[i]) * gy[k])
        out[i] = s
    return out


@nb.njit(cache=True)
def predictor(x, y, vx, vy, ax, ay, g, dt, rows):
    """Eqs. 7-8 on ``rows``, in place: v* = v^n + (nu lap v^n - g e_y) dt, with the viscous
    acceleration (ax, ay) of Eq. 3, and r* = r^n + v* dt. Returns r^n and v^n of the rows
    (the corrector's start). One compiled loop: the same operations as numpy over the rows,
    without the fancy-indexed temporaries (most of the step's Python time)."""
    m = rows.size
    xn = np.empty(m)
    yn = np.empty(m)
    vxn = np.empty(m)
    vyn = np.empty(m)
    for k in range(m):
        i = rows[k]
        xn[k] = x[i]
        yn[k] = y[i]
        vxn[k] = vx[i]
        vyn[k] = vy[i]
        vx[i] = vxn[k] + ax[i] * dt
        vy[i] = vyn[k] + (ay[i] - g) * dt
        x[i] = xn[k] + vx[i] * dt
        y[i] = yn[k] + vy[i] * dt
    return xn, yn, vxn, vyn


@nb.njit(cache=True)
def corrector(x, y, vx, vy, gpx, gpy, xn, yn, vxn, vyn, dt, rows):
    """Eqs. 9-10 on ``rows``, in place: v^{n+1} = v* - (grad P / rho) dt (gpx, gpy = grad P / rho)
    and r^{n+1} = r^n + (v^{n+1} + v^n) dt / 2, from the predictor's r^n, v^n."""
    for k in range(rows.size):
        i = rows[k]
        vx[i] -= gpx[i] * dt
        vy[i] -= gpy[i] * dt
        x[i] = xn[k] + 0.5 * (vx[i] + vxn[k]) * dt
        y[i] = yn[k] + 0.5 * (vy[i] + vyn[k]) * dt


@nb.njit(cache=True, parallel=True)
def viscous_term(x, y, vx, vy, vol, nu, start, nbr, h, kernel, eta2, rows):
    """Eq. 3, nu lap v_i = sum_j 2 nu V_j (r_ij . grad W_ij)/(r_ij^2 + eta^2) v_ij (rho, nu uniform).

    Evaluates the kernel itself because it runs at r^n, before the shared pair arrays at r*.
    """
    ax = np.zeros(x.size)
    ay = np.zeros(x.size)
    lim2 = (2.0 * h) * (2.0 * h)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        sx = 0.0
        sy = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            c = 2.0 * nu * vol[j] * kernel_dw(r, h, kernel) * r / (r2 + eta2)
            # every candidate is evaluated and the skin's pairs selected out: the test as a
            # branch mispredicted once the lattice had moved (docs/benchmarks.md, session 22)
            c = c if (r2 < lim2) & (r2 > 0.0) else 0.0
            sx += c * (vx[i] - vx[j])
            sy += c * (vy[i] - vy[j])
        ax[i] = sx
        ay[i] = sy
    return ax, ay


@nb.njit(cache=True, parallel=True)
def pressure_gradient(p, vol, rho, start, nbr, gx, gy, rows, use, mps):
    """Eq. 2, (grad P / rho)_i = sum_j m_j (P_i/rho^2 + P_j/rho^2) grad_i W_ij.

    Only neighbours with ``use[j]`` count: dry wall particles (above the water) stand for
    air, which has no particles, so they must not push with the P_i term.

    Rows with ``mps[i]`` use the neighbourhood-minimum form of MPS (Koshizuka & Oka 1996)
    instead, sum_j V_j (P_j - P_min,i) grad_i W_ij / rho with P_min,i the least pressure of i
    and its neighbours: Eq. 2 equals the consistent difference form plus 2 P_i S_i
    (S_i = sum_j V_j grad_i W_ij), an error that grows with the hydrostatic pressure; here it is
    (P_i - P_min,i) S_i, of order |grad P| h, while every pair still pushes apart."""
    ox = np.zeros(p.size)
    oy = np.zeros(p.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        sx = 0.0
        sy = 0.0
        if mps[i]:
            ref = p[i]
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if use[j] and p[j] < ref:
                    ref = p[j]
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if use[j]:
                    c = vol[j] * (p[j] - ref) / rho
                    sx += c * gx[k]
                    sy += c * gy[k]
        else:
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                if not use[j]:
                    continue
                c = vol[j] * (p[i] + p[j]) / rho
                sx += c * gx[k]
                sy += c * gy[k]
        ox[i] = sx
        oy[i] = sy
    return ox, oy


@nb.njit(cache=True, inline="always")
def _moments(i, x, y, vol, start, nbr, gx, gy, f):
    """Kernel moments of particle i: B_i = -sum_j V_j grad W_ij (x) r_ij (L_i = B_i^-1, the
    kernel-gradient correction matrix), S_i = sum_j V_j grad W_ij, and the second moments
    M_aa = -sum_j V_j f_ij r_ij,a^2 (f_ij = r_ij . grad W_ij / (r_ij^2 + eta^2))."""
    b00 = 0.0
    b01 = 0.0
    b10 = 0.0
    b11 = 0.0
    s0 = 0.0
    s1 = 0.0
    mxx = 0.0
    myy = 0.0
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        dx = x[i] - x[j]
        dy = y[i] - y[j]
        v = vol[j]
        b00 -= v * gx[k] * dx
        b01 -= v * gx[k] * dy
        b10 -= v * gy[k] * dx
        b11 -= v * gy[k] * dy
        s0 += v * gx[k]
        s1 += v * gy[k]
        mxx -= v * f[k] * dx * dx
        myy -= v * f[k] * dy * dy
    return b00, b01, b10, b11, s0, s1, mxx, myy


@nb.njit(cache=True, inline="always")
def _difference_sums(i, phi, x, y, vol, start, nbr, gx, gy, use):
    """B_i = -sum_j V_j grad W_ij (x) r_ij (as in :func:`_moments`), the difference sum
    sum_j V_j (phi_j - phi_i) grad_i W_ij and S_i = sum_j V_j grad_i W_ij, all over the neighbours
    with ``use[j]``: (B00, B01, B10, B11, diff_x, diff_y, S_x, S_y)."""
    b00 = 0.0
    b01 = 0.0
    b10 = 0.0
    b11 = 0.0
    sx = 0.0
    sy = 0.0
    s0 = 0.0
    s1 = 0.0
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if not use[j]:
            continue
        v = vol[j]
        dx = x[i] - x[j]
        dy = y[i] - y[j]
        b00 -= v * gx[k] * dx
        b01 -= v * gx[k] * dy
        b10 -= v * gy[k] * dx
        b11 -= v * gy[k] * dy
        d = v * (phi[j] - phi[i])
        sx += d * gx[k]
        sy += d * gy[k]
        s0 += v * gx[k]
        s1 += v * gy[k]
    return b00, b01, b10, b11, sx, sy, s0, s1


@nb.njit(cache=True, parallel=True)
def corrected_gradient(phi, x, y, vol, start, nbr, gx, gy, rows):
    """First-order consistent gradient L_i sum_j V_j (phi_j - phi_i) grad_i W_ij.

    L_i = B_i^-1 is the kernel-gradient correction matrix (:func:`_moments`); exact for linear
    fields wherever L_i exists (the ``corrected`` pressure-gradient option).
    """
    ox = np.zeros(phi.size)
    oy = np.zeros(phi.size)
    every = np.ones(phi.size, np.bool_)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        b00, b01, b10, b11, sx, sy, _, _ = _difference_sums(i, phi, x, y, vol, start, nbr, gx, gy, every)
        det = b00 * b11 - b01 * b10
        if abs(det) > 1e-12:
            ox[i] = (b11 * sx - b01 * sy) / det
            oy[i] = (-b10 * sx + b00 * sy) / det
        else:
            ox[i] = sx
            oy[i] = sy
    return ox, oy


@nb.njit(cache=True)
def surface_gradient(phi, x, y, vol, start, nbr, gx, gy, rows, use, lam_min, ox, oy):
    """Kernel-corrected gradient on the free-surface ``rows``, written into ``ox``/``oy`` in place.

    Eq. 2 on a surface particle reads the pressure of a support cut by the surface: its
    difference part sees about half the pressure gradient (B_i's normal entry is near 1/2) and
    its 2 P_i S_i part pushes the particle off the water. Here the form of
    :func:`corrected_gradient` replaces it, over the neighbours with ``use[j]`` (as in
    :func:`pressure_gradient`, dry wall particles stand for air and are left out, of the sum and
    of B_i alike), where that support still spans both directions: the least eigenvalue of B_i's
    symmetric part is at least ``lam_min`` (1 in a full support, about 1/2 on a flat surface).
    Splash particles with a few neighbours keep what ``ox``/``oy`` hold. Returns the number of
    rows corrected."""
    done = 0
    for ii in range(rows.size):  # a few hundred surface rows: not worth the threads
        i = rows[ii]
        b00, b01, b10, b11, sx, sy, _, _ = _difference_sums(i, phi, x, y, vol, start, nbr, gx, gy, use)
        m = 0.5 * (b01 + b10)
        lam = 0.5 * (b00 + b11) - np.sqrt(0.25 * (b00 - b11) ** 2 + m * m)
        det = b00 * b11 - b01 * b10
        if lam < lam_min or det <= 0.0:
            continue
        ox[i] = (b11 * sx - b01 * sy) / det
        oy[i] = (-b10 * sx + b00 * sy) / det
        done += 1
    return done


@nb.njit(cache=True, parallel=True)
def laplacian_weights(x, y, vol, start, nbr, gx, gy, f, rows, schwaiger):
    """Per-pair weights a_ij with lap(phi)_i = sum_j a_ij (phi_i - phi_j).

    Plain form (Eq. 4): a_ij = 2 V_j (r_ij . grad W_ij)/(r_ij^2 + eta^2).
    Schwaiger (2008) form (DESIGN.md): a_ij = tau_i 2 V_j [f_ij + (L_i grad W_ij) . S_i]
    with S_i = sum_k V_k grad W_ik and tau_i = (1/d) sum_a [-sum_j V_j f_ij r_ij,a^2]^-1,
    which removes the first-order error 2 grad(phi) . S_i and renormalises the second moment
    where the kernel support is truncated (walls, free surface).
    """
    a = np.zeros(nbr.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        if not schwaiger:
            for k in range(start[i], start[i + 1]):
                a[k] = 2.0 * vol[nbr[k]] * f[k]
            continue
        b00, b01, b10, b11, s0, s1, mxx, myy = _moments(i, x, y, vol, start, nbr, gx, gy, f)
        det = b00 * b11 - b01 * b10
        if abs(det) > 1e-12 and mxx > 1e-12 and myy > 1e-12:
            l00 = b11 / det
            l01 = -b01 / det
            l10 = -b10 / det
            l11 = b00 / det
            tau = 0.5 * (1.0 / mxx + 1.0 / myy)
        else:
            l00 = 0.0
            l01 = 0.0
            l10 = 0.0
            l11 = 0.0
            tau = 1.0
        for k in range(start[i], start[i + 1]):
            lgx = l00 * gx[k] + l01 * gy[k]
            lgy = l10 * gx[k] + l11 * gy[k]
            a[k] = tau * 2.0 * vol[nbr[k]] * (f[k] + lgx * s0 + lgy * s1)
    return a


@nb.njit(cache=True, parallel=True)
def surface_weights(x, y, vol, start, nbr, gx, gy, rows, delta, a, diag, scale, use):
    """Free-surface rows of the PPE: p = 0 on the surface half a spacing outside the particle.

    The dynamic condition (zero pressure at the free surface) is imposed at
    r_i + delta n_i, n_i = -S_i/|S_i| the outward normal: p_i + delta n_i . grad p_i = 0 with the
    corrected gradient grad p_i = L_i sum_j V_j (p_j - p_i) grad_i W_ij. Written in the generic
    row form diag_i p_i + sum_j a_ij (p_i - p_j) = 0 (diag_i = -1). Particles without a usable
    normal or correction matrix fall back to the plain Dirichlet value p_i = 0 (Lee et al. 2008).
    The row is multiplied by ``scale`` (same solution; the solver passes 1/delta^2, the size of
    the Laplacian rows, see :class:`fluid_isph.solver.Solver`).

    The moments, the normal and the weights run over the neighbours with ``use[j]``. With every
    neighbour (``SolverConfig.surface_walls = "all"``) a dry wall particle (above the water, p = 0)
    enters as a neighbour at zero pressure, so a surface particle next to the wall sees air inside
    the wall as well as above the water, and the water at the contact line stays 13 % below
    hydrostatic pressure (docs/validation.md, session 25). ``"wet"`` leaves the dry wall particles
    out: they stand for air, which has no particles.
    """
    for ii in nb.prange(rows.size):
        i = rows[ii]
        diag[i] = -scale
        # B_i and S_i only: the difference sum of the phi passed (vol) is not used
        b00, b01, b10, b11, _, _, s0, s1 = _difference_sums(i, vol, x, y, vol, start, nbr, gx, gy, use)
        det = b00 * b11 - b01 * b10
        sn = np.sqrt(s0 * s0 + s1 * s1)
        ok = delta > 0.0 and sn > 0.0 and det > 0.25 * b00 * b11 and b00 > 0.0 and b11 > 0.0
        for k in range(start[i], start[i + 1]):
            if ok and use[nbr[k]]:
                nx = -s0 / sn
                ny = -s1 / sn
                lgx = (b11 * gx[k] - b01 * gy[k]) / det
                lgy = (-b10 * gx[k] + b00 * gy[k]) / det
                a[k] = scale * delta * vol[nbr[k]] * (nx * lgx + ny * lgy)
            else:
                a[k] = 0.0


@nb.njit(cache=True, parallel=True)
def apply_laplacian(phi, a, start, nbr, rows):
    """lap(phi)_i = sum_j a_ij (phi_i - phi_j) with weights from :func:`laplacian_weights`."""
    out = np.zeros(phi.size)
    for ii in nb.prange(rows.size):
        i = rows[ii]
        s = 0.0
        for k in range(start[i], start[i + 1]):
            s += a[k] * (phi[i] - phi[nbr[k]])
        out[i] = s
    return out


@nb.njit(cache=True)
def wall_force(p, vol, mass, rho, start, nbr, gx, gy, members, kind, fluid_kind):
    """Eq. 14, F = sum_{i in set} m_i sum_{j fluid} (m_j/rho_j) [-(P_j/rho_j + P_i/rho_i)] grad_i W_ij.

    Returns the force (Fx, Fy) on the wall particle set ``members`` [N per m of wall]."""
    fx = 0.0
    fy = 0.0
    for ii in range(members.size):
        i = members[ii]
        sx = 0.0
        sy = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if kind[j] == fluid_kind:
                c = -vol[j] * (p[j] + p[i]) / rho
                sx += c * gx[k]
                sy += c * gy[k]
        fx += mass[i] * sx
        fy += mass[i] * sy
    return fx, fy
