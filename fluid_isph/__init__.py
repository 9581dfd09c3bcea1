"""2-D incompressible SPH (ISPH) solver for solitary waves on seawalls (Liang et al. 2017)."""
import os

# numba's OpenMP threads spin while they wait for work (libgomp: 300000 spins by default), then
# sleep. Spinning threads steal cores on a busy machine (a sweep, other jobs); sleeping ones cost a
# wake-up per parallel loop, and the PPE solver runs hundreds of short loops per step. 100000
# spins (docs/benchmarks.md, session 4: one PPE solve of the paper case at the CFL step) take
# 8.95 ms idle (10000 spins: 10.5, 300000: 8.7, passive: 27) and 17.8 ms beside two busy
# processes (10000 spins: not finished in 68 s). Set before numba starts its thread pool; a
# setting in the environment wins.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "100000")
