"""The solver keeps freed memory in the heap (solver._keep_freed_memory): a step's pair arrays
are allocated anew every step, and without it glibc gave them back to the kernel at each free
and faulted them in again at the next step."""
import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux") or not os.confstr("CS_GNU_LIBC_VERSION"),
                                reason="mallopt is glibc's")

PROBE = textwrap.dedent("""
    import resource
    import numpy as np
    from fluid_isph import operators as ops
    from fluid_isph.neighbours import NeighbourList
    from fluid_isph.solver import Solver, SolverConfig
    from fluid_isph.tank import build_tank

    dr = 0.01
    P = build_tank(1.2, 1.2, dr, h_ratio=1.2)
    Solver(P, SolverConfig(dr=dr, dt=1e-4))  # what the library does before any step
    x, y = P.x, P.y
    h = 1.2 * dr
    nl = NeighbourList(x, y, 2.3 * h)
    out = ops.support_pairs(x, y, nl.start, nl.nbr, h, 0, (0.1 * h) ** 2)
    print("bytes", out[2].nbytes)
    del out
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(20):
        out = ops.support_pairs(x, y, nl.start, nl.nbr, h, 0, (0.1 * h) ** 2)
        del out
    print("faults", (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0) / 20)
""")


def _faults(env_extra):
    env = {k: v for k, v in os.environ.items() if k not in ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_",
                                                            "GLIBC_TUNABLES")}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=400)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = dict(line.split() for line in out.stdout.splitlines())
    return int(lines["bytes"]), float(lines["faults"])


def test_repeated_pair_arrays_do_not_fault_pages_in_again():
    nbytes, faults = _faults({})
    # each call allocates five arrays of this size (over glibc's default 128 KiB mmap threshold)
    assert nbytes > 1 << 20
    assert faults < 10, f"{faults} page faults per call"


def test_a_malloc_setting_in_the_environment_wins():
    # glibc's own defaults, set explicitly: the library leaves them alone, and the arrays fault
    # in again at every call (what the fix removes, so the probe above measures the right thing)
    nbytes, faults = _faults({"MALLOC_TRIM_THRESHOLD_": str(128 << 10), "MALLOC_MMAP_THRESHOLD_": str(128 << 10)})
    assert faults > 0.5 * 5 * nbytes / 4096, f"{faults} page faults per call"
