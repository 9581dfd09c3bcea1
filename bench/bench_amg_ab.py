"""The compiled AMG solve of this checkout against another checkout's, on the same PPE systems.

    python bench/bench_amg_ab.py --other DIR [--t 2.0] [--systems 3] [--repeats 60] [--dr 0.008]
    (DIR: e.g. `git worktree add /tmp/old COMMIT --detach`)

Runs the paper case (H/h = 0.5, fixed wall, the validation scheme h = 1.3 dr, near-surface
shifting, density relaxation 0.05, the hydrostatic dry rule, CFL-adaptive steps) to --t seconds
with this checkout, then captures the next --systems assembled systems M p = b (and the warm
start x0 the solver got). Each system is solved --repeats times by this checkout's
``fluid_isph.amg.bicgstab_amg`` and by DIR's (its amg.py loaded as a separate module), the two
alternated solve by solve with hierarchies built from the same matrix. On a machine whose speed
drifts (a shared VM: the same solve took 22-36 ms in successive processes) only such interleaved
pairs compare; the median of the per-pair ratios is printed with each side's median and minimum,
the iterations, residuals and the largest difference of the two solutions.
"""
import argparse
import importlib.util
import os
import pickle
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numba  # noqa: E402
import numpy as np  # noqa: E402

from fluid_isph import amg  # noqa: E402
from fluid_isph.wavetank import WaveTank  # noqa: E402
from overrides import fixed_wall_config  # noqa: E402

SCHEME = ["h_ratio=1.3", "shifting_near_surface=1", "density_relax=0.05", "dry_rule=hydrostatic"]


def load_other(path):
    spec = importlib.util.spec_from_file_location("amg_other", Path(path) / "fluid_isph" / "amg.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["amg_other"] = mod  # importable by name: numba's on-disk cache refers to it
    spec.loader.exec_module(mod)
    return mod


def capture(dr, t_capture, count):
    tank = WaveTank(fixed_wall_config(dr, 0.5, "auto", SCHEME, t_end=4.0))
    ps = tank.solver.pressure
    real, got = ps.solve, []

    def grab(m, b, x0, split=None):
        # the solver passes an AssembledMatrix and the rows' split (the AMG layout)
        got.append((m.tocsr(copy=True), b.copy(), np.array(x0, copy=True)))
        return real(m, b, x0, split)

    while tank.t < t_capture:
        tank.step(0.0, 0.0)
    ps.solve = grab
    for _ in range(count):
        tank.step(0.0, 0.0)
    return got, tank.t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--other", required=True, help="root of the other checkout (a git worktree)")
    ap.add_argument("--t", type=float, default=2.0, help="simulated time of the first captured system [s]")
    ap.add_argument("--systems", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=60)
    ap.add_argument("--dr", type=float, default=0.008)
    ap.add_argument("--save", help="pickle the captured systems here (and reuse them if the file exists)")
    a = ap.parse_args(argv)
    other = load_other(a.other)
    print(f"bench_amg_ab: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, nproc {os.cpu_count()}, numba threads "
          f"{numba.get_num_threads()}, this {ROOT} against {a.other}")
    if a.save and Path(a.save).exists():
        systems, t = pickle.load(open(a.save, "rb"))
    else:
        t0 = time.perf_counter()
        systems, t = capture(a.dr, a.t, a.systems)
        print(f"   captured {len(systems)} systems up to t = {t:.4f} s in {time.perf_counter() - t0:.1f} s")
        if a.save:
            pickle.dump((systems, t), open(a.save, "wb"))
    ratios = []
    for k, (m, b, x0) in enumerate(systems):
        h_this, h_other = amg.build_hierarchy(m), other.build_hierarchy(m)
        ts = []
        for _ in range(a.repeats + 3):
            t0 = time.perf_counter()
            xo, io, ro = other.bicgstab_amg(m, b, x0, h_other)
            t1 = time.perf_counter()
            xt, it, rt = amg.bicgstab_amg(m, b, x0, h_this)
            ts.append((t1 - t0, time.perf_counter() - t1))
        ts = 1e3 * np.array(ts[3:])  # the first calls load the compiled code
        r = ts[:, 1] / ts[:, 0]
        ratios.extend(r)
        print(f"   system {k}: {m.shape[0]} unknowns, {m.nnz} nonzeros; iterations other {io} this {it}; residual "
              f"{ro:.3e} / {rt:.3e}; max |x_this - x_other| / max |x| {np.abs(xt - xo).max() / np.abs(xo).max():.1e}")
        print(f"      other: median {np.median(ts[:, 0]):.2f} ms (min {ts[:, 0].min():.2f}); this: median "
              f"{np.median(ts[:, 1]):.2f} ms (min {ts[:, 1].min():.2f}); median ratio this/other {np.median(r):.3f}")
    print(f"median ratio this/other over all pairs: {np.median(ratios):.3f}")


if __name__ == "__main__":
    main()
