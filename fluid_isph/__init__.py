"""2-D incompressible SPH (ISPH) solver for solitary waves on seawalls (Liang et al. 2017)."""
import os

# numba's OpenMP threads spin while they wait for work (libgomp: 300000 spins by default), then
# sleep. Spinning threads steal cores on a busy machine; sleeping ones cost a wake-up per parallel
# loop, and the PPE solver runs hundreds of short loops per step. Measured (docs/benchmarks.md,
# session 4): the adaptive paper case alone on the machine takes 113 s with 10000 spins and 84 s
# with 100000, but two 2-thread runs side by side finish in 94 s with 10000 spins and not within
# 280 s with 100000. The short spin is kept as the safe default; on a machine you have to
# yourself, GOMP_SPINCOUNT=100000 in the environment is faster. A setting there wins.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "10000")
