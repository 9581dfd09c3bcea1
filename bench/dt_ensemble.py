"""Is ``--dt auto`` equivalent to a fixed step? An ensemble of nudged steps, not one run of each.

    python bench/dt_ensemble.py                       # paper case, Rayleigh paddle, 5 fixed steps and 5 caps
    python bench/dt_ensemble.py --paddle goring --fixed 5e-4,4.99e-4 --caps 1.399e-3,1.395e-3
    python bench/dt_ensemble.py --H-over-h 0.1 --caps "" --fixed 5e-4,4.99e-4,4.98e-4   # spread only

The fixed-wall case's maxima change by several per cent when the step changes by 0.2 % (the
runup maximum of H/h = 0.5 at dr = 0.008: 1.2505 at dt = 5e-4, 1.3114 at 4.99e-4; docs/benchmarks.md,
session 21): the column of water next to the wall is one particle wide and stands a few
hundredths of h above or below its neighbours. One pair of runs therefore cannot show that two
step rules give "the same maxima within 1 %". This script runs ``python -m fluid_isph.cases.fixed_wall``
(through its ``run``, so with the case's gauges) for each fixed step of ``--fixed`` and, with
``--dt auto``, for each cap of ``--caps``, and prints for each run and each group:

- max R/h (the case's rule: top of the connected column in the 2 dr band at the wall), also
  smoothed over 0.02 s (``diagnostics.smoothed_max``);
- max F* smoothed over 0.02 s (the validation's peak rule) and raw (t > 0.3 s);
- wall time and steps.

Group lines give the mean, the sample standard deviation and the standard error of the mean over the
runs that finished (and, with ``--count-stopped-after T``, the runs that stopped on a fault after
t = T, e.g. particles lost at the paddle long after the maxima); the
comparison line gives (mean_auto - mean_fixed) / mean_fixed with its standard error from both
groups' (``sqrt(se_a^2 + se_f^2) / mean_fixed``). ``--jobs`` runs that many cases side by side,
each with one numba thread (on the 2-core machine two single-threaded runs finish sooner than two
two-threaded runs one after the other).
"""
import argparse
import math
import os
import shlex
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

DEFAULT_FIXED = "5e-4,4.99e-4,4.98e-4,5.01e-4,5.02e-4"
DEFAULT_CAPS = "static,1.395e-3,1.39e-3,1.385e-3,1.38e-3"


def one_run(job):
    """One case run in a worker; returns its maxima and cost."""
    kind, step, eps, t_end, paddle, options, threads, out = job
    import numba

    from fluid_isph.cases import fixed_wall
    from fluid_isph.diagnostics import smoothed_max

    numba.set_num_threads(threads)
    args = fixed_wall.parser().parse_args(_case_argv(kind, step, eps, t_end, paddle, options)
                                          + ["--no-progress", "--out", out])
    t0 = time.perf_counter()
    code, tank, rows = fixed_wall.run(args)
    wall = time.perf_counter() - t0
    if not rows:
        return {"kind": kind, "step": step, "code": code, "steps": 0, "wall": wall}
    t = np.array([r["t"] for r in rows])
    f = np.array([r["force_ratio"] for r in rows])
    R = np.array([r["runup_over_h"] for r in rows])
    # the case summary's rules: raw force after its start-up transient, its smoothing window
    late = t > fixed_wall.SETTLE_TIME
    fs, tfs = smoothed_max(t, f, window=fixed_wall.SMOOTH_WINDOW, t_min=fixed_wall.SETTLE_TIME)
    Rs, tRs = smoothed_max(t, R, window=fixed_wall.SMOOTH_WINDOW, t_min=fixed_wall.SETTLE_TIME)
    return {"kind": kind, "step": step, "code": code, "steps": len(rows), "wall": wall, "t_stop": float(t[-1]),
            "R": float(R.max()), "tR": float(t[np.argmax(R)]), "R_s": Rs, "F_s": fs, "tF_s": tfs,
            "F_raw": float(f[late].max()) if late.any() else float("nan")}


def _case_argv(kind, step, eps, t_end, paddle, options):
    """The case command's arguments of one run: a fixed step, or the adaptive one capped at ``step``
    (None: the case's own static cap)."""
    if kind == "auto":
        dt = ["--dt", "auto"] + ([] if step is None else ["--dt-max", str(step)])
    else:
        dt = ["--dt", str(step)]
    return ["--H-over-h", str(eps), "--t-end", str(t_end), "--paddle", paddle, *dt, *options]


def _name(kind, step):
    if kind == "auto":
        return "cap static" if step is None else f"cap {step:g} s"
    return f"dt {step:g} s"


def stats(v):
    v = np.asarray(v, float)
    n = v.size
    sd = float(v.std(ddof=1)) if n > 1 else float("nan")
    return float(v.mean()), sd, sd / math.sqrt(n) if n > 1 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--H-over-h", type=float, default=0.5)
    ap.add_argument("--t-end", type=float, default=4.0)
    ap.add_argument("--paddle", default="rayleigh", help="wavemaker law (default rayleigh)")
    ap.add_argument("--fixed", default=DEFAULT_FIXED, help=f"fixed steps [s], comma-separated (default {DEFAULT_FIXED})")
    ap.add_argument("--caps", default=DEFAULT_CAPS,
                    help="caps of the adaptive step [s], comma-separated, 'static' for the case's own cap (the static CFL step), "
                    f"'' for none (default {DEFAULT_CAPS})")
    ap.add_argument("--jobs", type=int, default=2, help="runs side by side, one numba thread each (default 2)")
    ap.add_argument("--case-options", default="",
                    help="extra options of the case command for every run, one string; a single flag needs "
                    "'=' (--case-options=--shifting-near-surface), as argparse takes a separate value that "
                    "starts with '-' and has no space for an option of its own")
    ap.add_argument("--out", type=Path, default=Path("runs/dt_ensemble"), help="run folders (default runs/dt_ensemble)")
    ap.add_argument("--count-stopped-after", type=float, default=None, metavar="T",
                    help="count a run that stopped on a fault (exit 2) in its group's statistics if it got past "
                    "t = T s, with its maxima up to the stop (for faults after the maxima); default: never")
    a = ap.parse_args(argv)

    def steps(text, name):
        try:
            vals = [None if (name == "caps" and s.strip() == "static") else float(s) for s in text.split(",") if s.strip()]
        except ValueError:
            raise SystemExit(f"error: --{name} = {text!r} is not allowed; allowed: comma-separated steps in seconds")
        bad = [v for v in vals if v is not None and not (math.isfinite(v) and 0 < v <= 0.1)]
        if bad:
            raise SystemExit(f"error: --{name} value {bad[0]!r} is not allowed; allowed: (0, 0.1] s")
        return vals

    fixed, caps = steps(a.fixed, "fixed"), steps(a.caps, "caps")
    if not fixed and not caps:
        raise SystemExit("error: --fixed and --caps are both empty; give at least one step")
    if a.count_stopped_after is not None and not (math.isfinite(a.count_stopped_after)
                                                 and 0.0 < a.count_stopped_after <= a.t_end):
        raise SystemExit(f"error: --count-stopped-after = {a.count_stopped_after!r} is not allowed; allowed: "
                         f"(0, --t-end = {a.t_end:g}] s")
    if a.jobs < 1:
        raise SystemExit(f"error: --jobs = {a.jobs} is not allowed; allowed: >= 1")
    options = shlex.split(a.case_options)
    # refuse a bad case before any run
    from fluid_isph.cases import fixed_wall

    runs = [("fixed", v) for v in fixed] + [("auto", v) for v in caps]
    for kind, s in runs:
        try:
            argv_c = _case_argv(kind, s, a.H_over_h, a.t_end, a.paddle, options)
            fixed_wall.make_config(fixed_wall.parser().parse_args(argv_c)).validate()
        except (ValueError, SystemExit) as e:
            raise SystemExit(f"error: {_name(kind, s)}: {e}")

    threads = 1 if a.jobs > 1 else (os.cpu_count() or 1)
    jobs = [(kind, s, a.H_over_h, a.t_end, a.paddle, options, threads, str(a.out / _name(kind, s).replace(" ", "_")))
            for kind, s in runs]
    print(f"dt_ensemble: H/h = {a.H_over_h:g}, {a.paddle} paddle, fixed steps {fixed}, caps {caps}, "
          f"{a.jobs} job(s), load {os.getloadavg()[0]:.1f}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}",
          flush=True)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=a.jobs) as ex:
        res = list(ex.map(one_run, jobs))
    print(f"\n| run | exit | steps | wall [s] | max R/h (t) | max R/h smoothed 0.02 s | max F* smoothed 0.02 s | max F* raw |")
    print("|---|---|---|---|---|---|---|---|")
    for r in res:
        name = _name(r["kind"], r["step"])
        if "R" not in r:
            print(f"| {name} | {r['code']} | 0 | {r['wall']:.0f} | | | | |")
            continue
        print(f"| {name} | {r['code']} | {r['steps']} | {r['wall']:.0f} | {r['R']:.4f} ({r['tR']:.3f} s) | "
              f"{r['R_s']:.4f} | {r['F_s']:.4f} | {r['F_raw']:.4f} |")
    def counted(r):
        if "R" not in r:
            return False
        if r["code"] == 0:
            return True
        return r["code"] == 2 and a.count_stopped_after is not None and r["t_stop"] >= a.count_stopped_after

    groups = {k: [r for r in res if r["kind"] == k and counted(r)] for k in ("fixed", "auto")}
    for r in res:
        if "R" in r and r["code"] != 0:
            print(f"{_name(r['kind'], r['step'])}: stopped at t = {r['t_stop']:.3f} s (exit {r['code']}); "
                  + ("counted, with its maxima up to the stop" if counted(r) else "not counted"))
    keys = [("R", "max R/h"), ("R_s", "max R/h smoothed"), ("F_s", "max F* smoothed"), ("F_raw", "max F* raw")]
    print()
    for k, rows in groups.items():
        if not rows:
            continue
        parts = []
        for key, label in keys:
            m, sd, se = stats([r[key] for r in rows])
            parts.append(f"{label} {m:.4f} (sd {sd:.4f}, se {se:.4f})")
        walls = sorted(r["wall"] for r in rows)
        print(f"{k}: {len(rows)} runs; " + "; ".join(parts) + f"; wall median {walls[len(walls) // 2]:.0f} s")
    if groups["fixed"] and groups["auto"]:
        parts = []
        for key, label in keys:
            mf, _, sef = stats([r[key] for r in groups["fixed"]])
            ma, _, sea = stats([r[key] for r in groups["auto"]])
            err = math.hypot(sef, sea) / abs(mf) if math.isfinite(sef) and math.isfinite(sea) else float("nan")
            parts.append(f"{label} {100 * (ma - mf) / abs(mf):+.2f} % (se {100 * err:.2f} points)")
        print("auto against fixed: " + "; ".join(parts))
    print(f"total {time.perf_counter() - t0:.0f} s")
    return 0 if all(r.get("code") == 0 for r in res) else 2


if __name__ == "__main__":
    sys.exit(main())
