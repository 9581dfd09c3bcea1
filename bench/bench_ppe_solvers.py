"""PPE solver comparison on one assembled pressure system of a settled hydrostatic tank.

    python bench/bench_ppe_solvers.py                  # dr = 0.008, 200 settling steps, 7 repeats

The tank is the one of bench_hydrostatic.py (2.5 m x 0.2 m snapped to whole particles: 2.496 m x
0.2 m, 7800 fluid particles at dr = 0.008). It runs --settle steps with the default solver, then
one more step during which the system M p = b that ``Solver.step`` assembles is captured by
wrapping that solver instance's ``pressure.solve`` (nothing in fluid_isph is changed; the captured
M, b and x0 are exactly what the solver would solve; x0 = the previous step's pressure).

Each option is timed cold (x0 = 0) and warm (x0 = previous step's pressure) at --tol, --repeats
times; median time, iterations, true relative residual ||b - Mx||/||b||, and the pressure
difference against the direct (SuperLU) solution are printed. fluid_isph.ppe.PressureSolver is
used for the four production options; pyamg variants (and the setup/solve split) are built here.
A second captured system, --lag steps later, checks reusing one AMG hierarchy across steps.
"""
import argparse
import math
import os
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numba  # noqa: E402
import numpy as np  # noqa: E402
import pyamg  # noqa: E402
import scipy  # noqa: E402
import scipy.sparse.linalg as spla  # noqa: E402

from fluid_isph.ppe import SOLVERS, PressureSolver  # noqa: E402
from fluid_isph.solver import Solver, SolverConfig  # noqa: E402
from fluid_isph.tank import build_tank  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_hydrostatic import DEPTH, LENGTH, snap  # noqa: E402


def capture_systems(dr, dt, settle, lag, h_ratio):
    """Run the tank; return the systems (M, b, x0) assembled at step settle+1 and settle+1+lag."""
    _, length = snap(LENGTH, dr)
    _, depth = snap(DEPTH, dr)
    cfg = SolverConfig(dr=dr, dt=dt, h_ratio=h_ratio, u_ref=math.sqrt(9.81 * depth))
    P = build_tank(length, depth, dr, wall_height=1.5 * depth, h_ratio=h_ratio, rho=cfg.rho)
    s = Solver(P, cfg)
    for _ in range(settle):
        s.step()
    got = []
    real = s.pressure.solve

    def grab(m, b, x0, split=None):
        # the solver passes an AssembledMatrix and the rows' split (the AMG layout)
        got.append((m.tocsr(copy=True), b.copy(), np.array(x0, copy=True)))
        return real(m, b, x0, split)

    s.pressure.solve = grab  # instance attribute only; class untouched
    s.step()
    for _ in range(lag):
        s.step()
    return got[0], got[-1], s, length, depth


def timed(fn, repeats):
    ts, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), max(ts), out


def relres(m, b, x):
    return float(np.linalg.norm(b - m @ x) / np.linalg.norm(b))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dr", type=float, default=0.008)
    ap.add_argument("--dt", type=float, default=5e-4)
    ap.add_argument("--settle", type=int, default=200, help="steps before the captured one (default 200)")
    ap.add_argument("--lag", type=int, default=10, help="steps between the two captured systems (default 10)")
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--maxiter", type=int, default=500, help="as SolverConfig.maxiter (default 500)")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--h-ratio", type=float, default=1.2)
    ap.add_argument("--threads", type=int, default=None, help="numba threads for the settling run")
    args = ap.parse_args(argv)
    # fluid_isph.ppe calls scipy gmres without callback_type (legacy: one callback per inner iteration)
    warnings.filterwarnings("ignore", message=".*callback_type.*", category=DeprecationWarning)
    if args.threads is not None:
        numba.set_num_threads(args.threads)
    print(f"bench_ppe_solvers: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, host {platform.node()}, nproc {os.cpu_count()}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, scipy {scipy.__version__}, pyamg {pyamg.__version__}, numpy {np.__version__}")
    print(f"   load avg at start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    t0 = time.perf_counter()
    (m, b, x0), (m2, b2, x02), s, length, depth = capture_systems(args.dr, args.dt, args.settle, args.lag, args.h_ratio)
    n = m.shape[0]
    asym = spla.norm(m - m.T) / spla.norm(m)
    print(f"   tank {length:.4g} m x {depth:.4g} m, dr = {args.dr:g}, dt = {args.dt:g}; captured step {args.settle + 1} "
          f"(t = {(args.settle + 1) * args.dt:.4g} s) after {time.perf_counter() - t0:.1f} s of settling")
    print(f"   system: {n} unknowns, {m.nnz} nonzeros ({m.nnz / n:.1f}/row), ||M - M^T||_F/||M||_F = {asym:.3g}; "
          f"tol = {args.tol:g}, maxiter = {args.maxiter}, {args.repeats} repeats (median [min, max])")

    xd = spla.splu(m.tocsc(), permc_spec="COLAMD").solve(b)
    pref = np.abs(xd).max()
    print(f"   direct solution: max |p| = {pref:.5g} Pa, residual {relres(m, b, xd):.2e}; "
          f"warm start x0 vs it: max |x0 - p| = {np.abs(x0 - xd).max():.3g} Pa, "
          f"initial residual {relres(m, b, x0):.2e}")

    rows = []

    def report(label, start, fn, xfun=lambda o: o[0], itfun=lambda o: o[1]):
        med, lo, hi, out = timed(fn, args.repeats)
        x = xfun(out)
        it = itfun(out)
        dp = np.abs(x - xd).max()
        rows.append((label, start, med, it, relres(m, b, x), dp))
        print(f"   {label:<44s} {start:<5s} {1e3 * med:9.2f} ms [{1e3 * lo:8.2f}, {1e3 * hi:8.2f}]  it {it!s:>5s}  "
              f"res {relres(m, b, x):.2e}  max|p-p_direct| {dp:.2e} Pa ({dp / pref:.1e} rel)", flush=True)

    print("\n== production options (fluid_isph.ppe.PressureSolver; time includes AMG setup / LU factorisation)")
    zero = np.zeros(n)
    for name in SOLVERS:
        ps = PressureSolver(name, args.tol, args.maxiter)
        for start, xs in (("cold", zero), ("warm", x0)):
            report(f"{name}", start, lambda ps=ps, xs=xs: (ps.solve(m, b, xs), ps.last_iterations))

    print("\n== AMG setup / solve split and variants (pyamg, BiCGSTAB-accelerated unless noted; warm start)")
    variants = {
        "SA nonsym max_coarse=200 (production)": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric", max_coarse=200),
        "SA nonsym defaults (max_coarse=10)": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric"),
        "SA hermitian max_coarse=200": lambda A: pyamg.smoothed_aggregation_solver(A, max_coarse=200),
        "SA nonsym, no prolongator smoothing": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric", max_coarse=200, smooth=None),
        "SA nonsym, evolution strength": lambda A: pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric", max_coarse=200, strength="evolution"),
        "SA nonsym, GS smoothers (not block)": lambda A: pyamg.smoothed_aggregation_solver(
            A, symmetry="nonsymmetric", max_coarse=200, presmoother=("gauss_seidel", {"sweep": "symmetric"}),
            postsmoother=("gauss_seidel", {"sweep": "symmetric"})),
        "RS classical theta=0.25": lambda A: pyamg.ruge_stuben_solver(A, max_coarse=200),
        "RS classical theta=0.5": lambda A: pyamg.ruge_stuben_solver(A, strength=("classical", {"theta": 0.5}), max_coarse=200),
    }
    hier = {}
    for label, build in variants.items():
        try:
            med, lo, hi, ml = timed(lambda: build(m), args.repeats)
        except Exception as e:  # a variant that pyamg rejects is reported, not fatal
            print(f"   {label:<44s} setup failed: {type(e).__name__}: {e}")
            continue
        hier[label] = ml
        cx = ml.operator_complexity()
        print(f"   {label:<44s} setup {1e3 * med:9.2f} ms [{1e3 * lo:8.2f}, {1e3 * hi:8.2f}]  levels {len(ml.levels)}  "
              f"operator complexity {cx:.2f}")
        for accel in ("bicgstab", "gmres") if "production" in label else ("bicgstab",):
            def sol(ml=ml, accel=accel):
                res = []
                x = ml.solve(b, x0=x0.copy(), tol=args.tol, maxiter=args.maxiter, accel=accel, residuals=res)
                return x, max(len(res) - 1, 0)
            report(f"  solve only ({accel})", "warm", sol)
            if accel == "bicgstab":
                med_s = rows[-1][2]
        print(f"   {'':<44s} setup + solve (bicgstab) {1e3 * (med + med_s):9.2f} ms")

    print(f"\n== reuse: hierarchy built on step {args.settle + 1}, solving step {args.settle + 1 + args.lag}'s system (warm)")
    xd2 = spla.splu(m2.tocsc(), permc_spec="COLAMD").solve(b2)
    dm = spla.norm(m2 - m) / spla.norm(m) if m2.shape == m.shape else float("nan")
    print(f"   ||M2 - M1||_F/||M1||_F = {dm:.3g}")
    for label in ("SA nonsym max_coarse=200 (production)", "RS classical theta=0.25"):
        if label not in hier or m2.shape != m.shape:
            continue
        ml = hier[label]
        M = ml.aspreconditioner(cycle="V")

        def sol2(M=M):
            it = [0]
            x, info = spla.bicgstab(m2, b2, x0=x02.copy(), rtol=args.tol, atol=0.0, maxiter=args.maxiter, M=M,
                                    callback=lambda _: it.__setitem__(0, it[0] + 1))
            return x, it[0]
        med, lo, hi, (x, it) = timed(sol2, args.repeats)
        print(f"   {label:<44s} scipy bicgstab + old V-cycle: {1e3 * med:8.2f} ms [{1e3 * lo:.2f}, {1e3 * hi:.2f}]  it {it}  "
              f"res {relres(m2, b2, x):.2e}  max|p-p_direct| {np.abs(x - xd2).max():.2e} Pa")
    ps = PressureSolver("amg", args.tol, args.maxiter)
    med, lo, hi, x = timed(lambda: ps.solve(m2, b2, x02.copy()), args.repeats)
    print(f"   {'production amg on step 2 (fresh setup)':<44s} {1e3 * med:8.2f} ms [{1e3 * lo:.2f}, {1e3 * hi:.2f}]  "
          f"it {ps.last_iterations}  res {relres(m2, b2, x):.2e}")
    print(f"\n   load avg at end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
