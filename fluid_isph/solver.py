"""Projection ISPH solver (Lee et al. 2008 as used by Liang et al. 2017), Eqs. 7-12.

One step, n -> n+1:
  1. neighbour list (radius 2h + skin), shared by every operator of the step and kept over the
     following steps while no particle has moved skin/2 since it was built (a Verlet list);
  2. predictor, Eqs. 7-8: v* = v^n + (nu lap v^n + g) dt, r* = r^n + v* dt;
  3. moving wall sets go to their t^{n+1} position and velocity;
  4. free surface from the position divergence at r* (Eq. 13, threshold 1.5);
  5. PPE (Eq. 11, Laplacian Eq. 4 or Schwaiger's, source Eq. 12) solved for p^{n+1};
  6. corrector, Eqs. 9-10: v^{n+1} = v* - (grad P / rho) dt, r^{n+1} = r^n + (v^{n+1} + v^n) dt/2;
     grad P by Eq. 2 (or ``gradient``), on the free surface with ``surface_gradient = "corrected"``
     the kernel-corrected form (not in the paper);
  7. particle shifting (not in the paper), with ``shifting_correct`` the velocity moved with it.
"""
import ctypes
import functools
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from . import operators as ops
from . import ppe
from .kernels import KERNELS, kernel_value, lattice_kernel_sum
from .neighbours import NeighbourList
from .particles import FLUID, Particles


def _single_threaded_blas():
    """BLAS threads (pyamg's coarse solve) busy-wait and starve numba's threads on a small
    machine; one BLAS thread is measurably faster here (docs/benchmarks.md)."""
    try:
        import pyamg  # noqa: F401 - loads scipy's own OpenBLAS, which must be limited too
        import scipy.linalg  # noqa: F401
        from threadpoolctl import threadpool_limits

        threadpool_limits(1, user_api="blas")
    except ImportError:  # pragma: no cover - threadpoolctl is a declared dependency
        pass


@functools.cache
def _keep_freed_memory():
    """Keep freed memory in the process's heap (glibc ``mallopt``: trim threshold 1 GiB, mmap
    threshold 256 MiB). Every step allocates its pair, neighbour and matrix arrays anew (about
    10 MB at dr = 0.008); glibc handed such blocks back to the kernel when they were freed and
    the next step faulted them in again, page by page: 1300 page faults and 3 ms in each pair
    kernel call on this VM, 11 % of the paper case (docs/benchmarks.md, session 18). Once per
    process; not on other C libraries, and a ``MALLOC_TRIM_THRESHOLD_``, ``MALLOC_MMAP_THRESHOLD_``
    or ``GLIBC_TUNABLES`` setting in the environment wins."""
    env = os.environ
    if any(k in env for k in ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_", "GLIBC_TUNABLES")):
        return
    try:
        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    m_trim_threshold, m_mmap_threshold = -1, -3  # glibc's <malloc.h>
    mallopt(m_mmap_threshold, 256 << 20)
    mallopt(m_trim_threshold, 1 << 30)


class SimulationError(RuntimeError):
    """A fault detected during a run (NaN, particles escaping, ...)."""


LAPLACIANS = ("plain", "schwaiger")
GRADIENTS = ("symmetric", "corrected", "mps")
SURFACE_GRADIENTS = ("same", "corrected")
# least eigenvalue of B_i's symmetric part for the surface correction (flat surface: about 1/2)
SURFACE_GRADIENT_LAM_MIN = 0.25
SURFACE_BCS = ("offset", "dirichlet")
DRY_RULES = ("full", "hydrostatic")
SURFACE_WALLS = ("all", "wet")  # the wall neighbours of the free-surface rows (operators.surface_weights)
SURFACE_ROW_SCALE = 1.0  # free-surface PPE rows are multiplied by this / delta^2 (Solver.step)
CFL_MAX = 0.25
VISCOUS_MAX = 0.125


def density_relaxation(vol, start, nbr, w, rows, w0, n0, alpha, rho, dt):
    """PPE source term that relaxes the particle number density n_i = sum_j V_j W_ij of ``rows``
    towards its start-lattice value n0 (not in the paper; the density-invariance source of Shao &
    Lo 2003, relaxed by ``alpha`` as in Asai et al. 2012): -rho alpha (n_i / n0 - 1) / dt^2, so that
    the projected velocity has the divergence alpha (n_i / n0 - 1) / dt, which expands a compressed
    region by the fraction alpha of its density error per step. Returns the term for every
    particle (zero outside ``rows``). The divergence-free projection alone lets the particle
    spacing drift: the column in front of the seawall packed 2 % too densely in 2.6 s
    (docs/validation.md, session 8)."""
    n = ops.kernel_sum(vol, start, nbr, w, rows, w0)
    out = np.zeros(vol.size)
    out[rows] = -rho * alpha * (n[rows] / n0 - 1.0) / dt**2
    return out


def shifting_step(dt, dt_ref):
    """The step the shifting's D = A h |v| dt is taken over (not in the paper).

    Without a reference (``dt_ref`` = 0), and for steps up to it, the step itself. A step longer
    than ``dt_ref`` takes sqrt(dt dt_ref), i.e. sqrt(dt_ref/dt) of the plain shift. The next
    projection removes the divergence a shift of size s leaves, an energy of order s^2, once a
    step; with s ~ dt that loss grows as dt per unit time (docs/validation.md, session 20: 9.9 %
    at dt = 1e-3 against 4.9 % at 5e-4). With s ~ sqrt(dt dt_ref) it is the reference step's at
    any longer step, so a CFL-adaptive run dissipates as a run at dt_ref does (docs/benchmarks.md,
    session 22)."""
    if dt_ref <= 0.0 or dt <= dt_ref:
        return dt
    return math.sqrt(dt * dt_ref)


@dataclass
class SolverConfig:
    """Numerical parameters of the fluid solver (SI units)."""

    dr: float
    dt: float = 5e-4
    adaptive: bool = False
    h_ratio: float = 1.2
    kernel: str = "cubic"
    laplacian: str = "schwaiger"
    gradient: str = "symmetric"
    surface_gradient: str = "same"
    solver: str = "amg"
    tol: float = 1e-8
    maxiter: int = 500
    rho: float = 1000.0
    nu: float = 1e-6
    g: float = 9.81
    fs_threshold: float = 1.5
    fs_normal: float = 0.3
    surface_bc: str = "offset"
    surface_offset: float = 0.5
    shifting: float = 2.0
    shifting_near_surface: bool = False
    shifting_vfloor: float = 0.0
    shifting_anticlump: float = 0.0
    shifting_correct: bool = False
    shifting_dt_ref: float = 0.0
    wall_guard: bool = True
    skin: float = 0.3
    eta_ratio: float = 0.1
    u_ref: float = 0.0
    density_relax: float = 0.0
    dry_rule: str = "full"
    surface_walls: str = "all"

    @property
    def h(self):
        return self.h_ratio * self.dr

    def step_size(self, v_max):
        """Time step: the fixed ``dt``, or with ``adaptive`` the CFL step CFL_MAX h / v_max of
        the fastest fluid particle, capped by the configured ``dt`` (the static limit)."""
        if not self.adaptive or v_max <= 0.0:
            return self.dt
        return min(self.dt, CFL_MAX * self.h / v_max)

    def dt_limit(self):
        """Largest allowed dt and the limit that sets it: CFL (C = 0.25 on the reference
        speed u_ref, e.g. the long-wave celerity) or viscous (0.125 h^2 / nu)."""
        lims = []
        if self.nu > 0:
            lims.append((VISCOUS_MAX * self.h**2 / self.nu, f"viscous limit {VISCOUS_MAX} h^2/nu with h = {self.h:.4g} m, nu = {self.nu:.4g} m^2/s"))
        if self.u_ref > 0:
            lims.append((CFL_MAX * self.h / self.u_ref, f"CFL limit {CFL_MAX} h/u_ref with h = {self.h:.4g} m, u_ref = {self.u_ref:.4g} m/s"))
        return min(lims) if lims else (math.inf, "no limit")

    def validate(self):
        def bad(name, value, allowed):
            raise ValueError(f"{name} = {value!r} is not allowed; allowed: {allowed}")

        for name in ("dr", "dt", "rho", "g", "tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                bad(name, v, "a finite number > 0")
        if not (1.0 <= self.h_ratio <= 2.0):
            bad("h_ratio (h/dr)", self.h_ratio, "[1.0, 2.0]")
        if self.nu < 0:
            bad("nu", self.nu, ">= 0")
        if self.kernel not in KERNELS:
            bad("kernel", self.kernel, ", ".join(KERNELS))
        if self.laplacian not in LAPLACIANS:
            bad("laplacian", self.laplacian, ", ".join(LAPLACIANS))
        if self.gradient not in GRADIENTS:
            bad("gradient", self.gradient, ", ".join(GRADIENTS))
        if self.surface_gradient not in SURFACE_GRADIENTS:
            bad("surface_gradient", self.surface_gradient, ", ".join(SURFACE_GRADIENTS))
        if self.solver not in ppe.SOLVERS:
            bad("solver", self.solver, ", ".join(ppe.SOLVERS))
        if self.surface_bc not in SURFACE_BCS:
            bad("surface_bc", self.surface_bc, ", ".join(SURFACE_BCS))
        if not (0.0 <= self.surface_offset <= 2.0):
            bad("surface_offset", self.surface_offset, "[0, 2] (in units of dr)")
        if not (0.5 < self.fs_threshold < 2.0):
            bad("fs_threshold", self.fs_threshold, "(0.5, 2.0)")
        if not (0.0 <= self.shifting <= 10.0):
            bad("shifting", self.shifting, "[0, 10] (A of D = A h |v| dt; 0 turns shifting off)")
        if not (isinstance(self.shifting_vfloor, (int, float)) and 0.0 <= self.shifting_vfloor <= 10.0):
            bad("shifting_vfloor", self.shifting_vfloor, "[0, 10] m/s (speed floor of the shifting's D = A h max(|v|, U) dt)")
        if not (isinstance(self.shifting_anticlump, (int, float)) and 0.0 <= self.shifting_anticlump <= 1.0):
            bad("shifting_anticlump", self.shifting_anticlump,
                "[0, 1] (R of the shifting's anti-clumping weight 1 + R (W/W(dr))^4; 0 turns it off)")
        if not (isinstance(self.shifting_dt_ref, (int, float)) and 0.0 <= self.shifting_dt_ref <= 1.0):
            bad("shifting_dt_ref", self.shifting_dt_ref,
                "[0, 1] s (reference step of the shifting's dissipation, shifting_step(); 0 turns it off)")
        if not (isinstance(self.density_relax, (int, float)) and 0.0 <= self.density_relax <= 0.5):
            bad("density_relax", self.density_relax, "[0, 0.5] (fraction of the density error removed per step; 0 turns it off)")
        if self.dry_rule not in DRY_RULES:
            bad("dry_rule", self.dry_rule, ", ".join(DRY_RULES))
        if self.surface_walls not in SURFACE_WALLS:
            bad("surface_walls", self.surface_walls, ", ".join(SURFACE_WALLS))
        if not (0 < self.skin <= 1.0):
            bad("skin", self.skin, "(0, 1] (in units of h)")
        if self.maxiter < 1:
            bad("maxiter", self.maxiter, ">= 1")
        lim, why = self.dt_limit()
        if self.dt > lim:
            raise ValueError(f"dt = {self.dt!r} is not allowed; allowed: dt <= {lim:.6g} s ({why})")
        return self


@dataclass
class WallMotion:
    """Rigid translation of a wall set: displacement from rest and velocity."""

    members: np.ndarray
    x0: np.ndarray
    y0: np.ndarray
    disp: np.ndarray = field(default_factory=lambda: np.zeros(2))
    vel: np.ndarray = field(default_factory=lambda: np.zeros(2))


PHASES = ("neighbours", "operators", "ppe_assembly", "ppe_solve", "other")


class Solver:
    """ISPH time integrator over a :class:`Particles` set."""

    def __init__(self, particles: Particles, config: SolverConfig, moving=(), bounds=None):
        self.cfg = config.validate()
        _single_threaded_blas()
        _keep_freed_memory()
        self.P = particles
        self.t = 0.0
        self.n_step = 0
        self.kernel_id = KERNELS[config.kernel]
        # reference of the density relaxation: sum_j V_j W_ij on the start lattice
        self._w0 = float(kernel_value(0.0, config.h, config.kernel))
        self._w_dr = float(kernel_value(config.dr, config.h, config.kernel))
        self._n0 = lattice_kernel_sum(config.dr, config.h, config.kernel)
        self.fluid_rows = particles.fluid.astype(np.int64)
        self.wall_rows = particles.walls.astype(np.int64)
        self.pressure = ppe.PressureSolver(config.solver, config.tol, config.maxiter)
        self.motions = {
            name: WallMotion(m, particles.x[m].copy(), particles.y[m].copy())
            for name in moving
            for m in [particles.members(name)]
        }
        if bounds is None:
            w = self.wall_rows
            pad = 4 * config.h
            bounds = (particles.x[w].min() - pad, particles.x[w].max() + pad, particles.y[w].min() - pad, math.inf)
        self.bounds = bounds
        self.timers = dict.fromkeys(PHASES, 0.0)
        self.dt = config.dt
        self.wall_ax = np.zeros(particles.n)
        self.wall_ay = np.zeros(particles.n)
        self.last = {}
        self.is_surface = np.zeros(particles.n, bool)
        self.wet = np.zeros(particles.n, bool)  # the last step's wet wall particles (ppe.wall_extrapolation)
        self._hold = np.zeros(0, np.bool_)  # the wet set held by hold_wet_set (empty: none)
        self._support = None  # the last step's pairs inside the kernel support (wall force)
        self.neighbours = None  # the neighbour list, kept while it holds every pair within 2h
        self.n_neighbour_builds = 0
        self.ppe_order = None  # the PPE unknowns' order, tied to the pressure solver's hierarchy
        self.guard_hits = 0
        self.surface_corrected = 0

    # -- wall kinematics -------------------------------------------------------------
    def hold_wet_set(self):
        """Keep the wall particles' wet/dry set of the last step for the steps that follow, until
        :meth:`release_wet_set`: the implicit coupling's later iterates of a step then see the set
        of its first. Each flag is a switch in the step's equations; one wall particle at the
        threshold that flipped between iterates made the fixed-point map a step function, and a
        light wall's iteration stalled at 6e-6 against its tolerance of 1e-6
        (tests/test_cosim_implicit.py, docs/validation.md, session 26)."""
        self._hold = self.wet.copy()

    def release_wet_set(self):
        """Let every step decide its wet/dry set again (:meth:`hold_wet_set`)."""
        self._hold = np.zeros(0, np.bool_)

    def set_wall_motion(self, name, disp, vel):
        """Prescribe a wall set's displacement (dx, dy) and velocity (vx, vy) for the end of the next step."""
        m = self.motions[name]
        m.disp = np.asarray(disp, float).copy()
        m.vel = np.asarray(vel, float).copy()

    def _apply_wall_motion(self):
        """Move wall sets to t^{n+1}; their acceleration is the velocity change over the step."""
        P, dt = self.P, self.dt
        self.wall_ax[:] = 0.0
        self.wall_ay[:] = 0.0
        for m in self.motions.values():
            self.wall_ax[m.members] = (m.vel[0] - P.vx[m.members]) / dt
            self.wall_ay[m.members] = (m.vel[1] - P.vy[m.members]) / dt
            P.x[m.members] = m.x0 + m.disp[0]
            P.y[m.members] = m.y0 + m.disp[1]
            P.vx[m.members] = m.vel[0]
            P.vy[m.members] = m.vel[1]

    # -- one step ---------------------------------------------------------------------
    def next_dt(self):
        """Size of the next step (fixed, or CFL-adaptive from the current fluid velocities)."""
        fr = self.fluid_rows
        vmax = float(np.sqrt((self.P.vx[fr] ** 2 + self.P.vy[fr] ** 2).max())) if self.cfg.adaptive else 0.0
        return self.cfg.step_size(vmax)

    def _neighbour_list(self):
        """The kept neighbour list if it still holds every pair within 2h at the current
        positions, else a new one. Rebuilding every step cost about a tenth of the step
        (docs/benchmarks.md, session 23); at dt = 5e-4 a list lasts about five steps."""
        P, h = self.P, self.cfg.h
        nl = self.neighbours
        if nl is None or not nl.valid_for(P.x, P.y, 2.0 * h):
            nl = self.neighbours = NeighbourList(P.x, P.y, (2.0 + self.cfg.skin) * h)
            self.n_neighbour_builds += 1
        return nl

    def _ppe_order(self, n_unknowns):
        """The fluid rows in the order of the PPE's unknowns: sorted by x each time the AMG
        hierarchy is built, kept while it lives. The rows' particle order scrambles as the fluid
        moves; a band of columns, with each Gauss-Seidel block a contiguous stretch of the tank,
        made the solve a quarter faster from the 2.5 s state of the paper case
        (docs/benchmarks.md, session 23). Other solvers keep the particle order."""
        fr = self.fluid_rows
        if self.pressure.name != "amg":
            return fr
        if self.ppe_order is None or self.pressure.rebuild_due(n_unknowns):
            self.ppe_order = fr[np.argsort(self.P.x[fr], kind="stable")]
        return self.ppe_order

    def step(self, dt=None):
        """Advance one step of size ``dt`` (default :meth:`next_dt`)."""
        cfg, P = self.cfg, self.P
        self.dt = dt = self.next_dt() if dt is None else dt
        h, rho = cfg.h, cfg.rho
        eta2 = (cfg.eta_ratio * h) ** 2
        fr = self.fluid_rows
        tm = self.timers
        t0 = time.perf_counter()

        nl = self._neighbour_list()
        t1 = time.perf_counter()
        tm["neighbours"] += t1 - t0

        ax, ay = ops.viscous_term(P.x, P.y, P.vx, P.vy, P.vol, cfg.nu, nl.start, nl.nbr, h, self.kernel_id, eta2, fr)
        x_n, y_n, vx_n, vy_n = ops.predictor(P.x, P.y, P.vx, P.vy, ax, ay, cfg.g, dt, fr)
        self._apply_wall_motion()
        t2 = time.perf_counter()
        tm["operators"] += t2 - t1

        nl = self._neighbour_list()  # the walls have moved
        t3 = time.perf_counter()
        tm["neighbours"] += t3 - t2

        st, nb, w, gx, gy, f = ops.support_pairs(P.x, P.y, nl.start, nl.nbr, h, self.kernel_id, eta2)
        div_r, s_x, s_y = ops.position_divergence(P.x, P.y, P.vol, st, nb, gx, gy, fr)
        surf = ops.free_surface(div_r, s_x, s_y, h, fr, cfg.fs_threshold, cfg.fs_normal)
        sw, cw, gvx, gvy = ppe.wall_extrapolation(P.vx, P.vy, P.x, P.y, P.p, P.kind, P.nx, P.ny, self.wall_ax,
                                                 self.wall_ay, -cfg.g, st, nb, w, rho, dt, self.wall_rows,
                                                 cfg.dry_rule == "hydrostatic", self._hold)
        self.wet = sw > 0.0
        ex, ey = P.vx.copy(), P.vy.copy()
        wr = self.wall_rows
        ex[wr] = gvx[wr]
        ey[wr] = gvy[wr]
        div_v = ops.velocity_divergence(ex, ey, P.vol, st, nb, gx, gy, fr)
        inner = fr[~surf[fr]]
        srows = fr[surf[fr]]
        a = ops.laplacian_weights(P.x, P.y, P.vol, st, nb, gx, gy, f, inner, cfg.laplacian == "schwaiger")
        diag0 = np.zeros(P.n)
        if cfg.surface_bc == "offset":
            delta = cfg.surface_offset * cfg.dr
            # rows over delta^2, the Laplacian rows' size: unscaled, one particle changing class
            # spoilt the AMG hierarchy that the next steps reuse (docs/benchmarks.md, session 7)
            scale = SURFACE_ROW_SCALE / (delta if delta > 0 else cfg.dr) ** 2
            in_rows = (P.kind == FLUID) | self.wet if cfg.surface_walls == "wet" else np.ones(P.n, np.bool_)
            ops.surface_weights(P.x, P.y, P.vol, st, nb, gx, gy, srows, delta, a, diag0, scale, in_rows)
        src = rho * div_v / dt
        near = ops.near_surface(surf, nl.start, nl.nbr, fr) if (cfg.gradient == "mps" or cfg.shifting_near_surface
                                                      or cfg.density_relax > 0.0) else None
        if cfg.density_relax > 0.0:
            src += density_relaxation(P.vol, st, nb, w, fr[~near[fr]], self._w0, self._n0, cfg.density_relax, rho, dt)
        src[srows] = 0.0
        t4 = time.perf_counter()
        tm["operators"] += t4 - t3

        # the unknowns, in the kept order (:meth:`_ppe_order`) that only a new hierarchy may change:
        # every fluid row with the offset condition, the rows below the surface with Dirichlet's
        offset = cfg.surface_bc == "offset"
        order = self._ppe_order(fr.size if offset else inner.size)
        unknown = order if offset else order[~surf[order]]
        uidx = np.full(P.n, -1, np.int64)
        uidx[unknown] = np.arange(unknown.size)
        indptr, indices, data, b, split = ppe.assemble(st, nb, a, w, P.kind, uidx, unknown, sw, cw, src, diag0)
        m = ppe.build_matrix(indptr, indices, data, unknown.size)
        t5 = time.perf_counter()
        tm["ppe_assembly"] += t5 - t4

        pu = self.pressure.solve(m, b, P.p[unknown], split) if unknown.size else np.zeros(0)
        t6 = time.perf_counter()
        tm["ppe_solve"] += t6 - t5

        p = np.zeros(P.n)
        p[unknown] = pu
        ppe.wall_pressure(p, P.kind, st, nb, w, sw, cw, wr)
        if cfg.gradient != "corrected":
            # "mps": the free surface and its first neighbours keep Eq. 2 (the minimum form alone let
            # the surface particles scatter within half a period of a standing wave, docs/validation.md)
            mps = ~near if cfg.gradient == "mps" else np.zeros(P.n, np.bool_)
            use = (P.kind == FLUID) | (sw > 0.0)
            gpx, gpy = ops.pressure_gradient(p, P.vol, rho, st, nb, gx, gy, fr, use, mps)
        else:
            gpx, gpy = ops.corrected_gradient(p / rho, P.x, P.y, P.vol, st, nb, gx, gy, fr)
        if cfg.surface_gradient == "corrected" and cfg.gradient != "corrected":
            self.surface_corrected += ops.surface_gradient(p / rho, P.x, P.y, P.vol, st, nb, gx, gy, srows, use,
                                                           SURFACE_GRADIENT_LAM_MIN, gpx, gpy)
        ops.corrector(P.x, P.y, P.vx, P.vy, gpx, gpy, x_n, y_n, vx_n, vy_n, dt, fr)
        if cfg.shifting > 0.0:
            along = near if cfg.shifting_near_surface else surf
            grad_c = (ops.anticlump_gradient(P.vol, st, nb, w, gx, gy, fr, self._w_dr, cfg.shifting_anticlump)
                      if cfg.shifting_anticlump > 0.0 else None)
            dx, dy = ops.shifting(s_x, s_y, P.vx, P.vy, along, fr, cfg.shifting, h,
                                  shifting_step(dt, cfg.shifting_dt_ref), 0.1 * cfg.dr,
                                  cfg.shifting_vfloor, grad_c)
            if cfg.shifting_correct:
                # the div v field with the corrected fluid velocities: walls keep the fluid's
                # extrapolation, so a free-slip wall adds no shear
                ex[fr] = P.vx[fr]
                ey[fr] = P.vy[fr]
                vx1, vy1 = ops.shift_velocity_correction(ex, ey, P.x, P.y, P.vol, st, nb, gx, gy, f, fr, dx, dy)
                P.vx[fr] = vx1[fr]
                P.vy[fr] = vy1[fr]
            P.x[fr] += dx[fr]
            P.y[fr] += dy[fr]
        if cfg.wall_guard:
            self.guard_hits += ops.wall_guard(P.x, P.y, P.vx, P.vy, P.kind, P.nx, P.ny, P.face, nl.start, nl.nbr, fr,
                                              1.5 * cfg.dr)
        P.p[:] = p
        self.is_surface = surf
        self._support = (st, nb, gx, gy)
        # fixed steps: time from the step count (no accumulated round-off)
        self.t = (self.n_step + 1) * dt if not cfg.adaptive else self.t + dt
        self.n_step += 1
        self.last = {"ppe_residual": self.pressure.last_residual, "ppe_iterations": self.pressure.last_iterations,
                     "n_unknowns": int(unknown.size), "n_surface": int(surf.sum())}
        self._check()
        tm["other"] += time.perf_counter() - t6

    def _check(self):
        P, fr = self.P, self.fluid_rows
        x, y = P.x[fr], P.y[fr]
        if not (np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(P.p).all()):
            raise SimulationError(f"fluid blow-up at t = {self.t:.6g} s (step {self.n_step}): NaN or Inf in positions or pressure")
        x0, x1, y0, y1 = self.bounds
        out = (x < x0) | (x > x1) | (y < y0) | (y > y1)
        if out.any():
            k = int(np.flatnonzero(out)[0])
            raise SimulationError(
                f"{int(out.sum())} fluid particle(s) escaped the domain at t = {self.t:.6g} s (step {self.n_step}), "
                f"e.g. at ({x[k]:.4g}, {y[k]:.4g}) outside x in [{x0:.4g}, {x1:.4g}], y >= {y0:.4g}"
            )

    # -- diagnostics --------------------------------------------------------------------
    def wall_force(self, name, members=None):
        """Eq. 14 force (Fx, Fy) on the named wall set (or on explicit particle indices
        ``members``) at the last step [N/m]."""
        if self._support is None:
            return 0.0, 0.0
        P = self.P
        st, nb, gx, gy = self._support
        members = P.members(name).astype(np.int64) if members is None else np.asarray(members, np.int64)
        return ops.wall_force(P.p, P.vol, P.mass, self.cfg.rho, st, nb, gx, gy, members, P.kind, FLUID)
