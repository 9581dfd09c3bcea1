"""Linear stability of the start lattice under Eq. 2's background-pressure term, per kernel and h/dr.

    python bench/lattice_stability.py [--kernels cubic,wendland] [--h-ratios 1.1,1.2,...] [--dr 0.008] [--depth 0.2]

For each kernel, smoothing ratio and lattice (square: the tanks' start lattice; hex: the same area
per particle) prints the least eigenvalue of D(k) over the Brillouin zone (fluid_isph.stability;
>= 0: stable), the wave vector and the transverse share of that mode, and its e-folding rate
under the hydrostatic pressure at the bottom of a tank of depth --depth at spacing --dr. A
transverse mode is seen neither by the pressure Poisson equation nor by the shifting.
"""
import argparse
import math
import sys

from fluid_isph.kernels import KERNELS
from fluid_isph.stability import LATTICES, growth_rate, lattice_stability


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kernels", default="cubic,wendland")
    ap.add_argument("--h-ratios", default="1.1,1.15,1.2,1.22,1.24,1.26,1.28,1.3,1.35,1.4,1.5,1.6,1.8,2.0")
    ap.add_argument("--dr", type=float, default=0.008, help="particle spacing [m] (default 0.008)")
    ap.add_argument("--depth", type=float, default=0.2, help="water depth for the bottom pressure [m] (default 0.2)")
    ap.add_argument("--g", type=float, default=9.81)
    ap.add_argument("--nk", type=int, default=121, help="k grid per direction (default 121)")
    a = ap.parse_args(argv)
    kernels = a.kernels.split(",")
    for k in kernels:
        if k not in KERNELS:
            ap.error(f"--kernels: {k!r} is not allowed; allowed: {', '.join(KERNELS)}")
    try:
        ratios = [float(v) for v in a.h_ratios.split(",")]
    except ValueError:
        ap.error(f"--h-ratios = {a.h_ratios!r} is not allowed; it must be comma-separated numbers")
    for name, v, lo in (("h-ratios", min(ratios), 0.5), ("dr", a.dr, 0.0), ("depth", a.depth, 0.0), ("nk", a.nk, 3)):
        if not (math.isfinite(v) and v > lo):
            ap.error(f"--{name} = {v!r} is not allowed; it must be > {lo}")
    p_over_rho = a.g * a.depth
    print(f"bottom pressure P/rho = {p_over_rho:.4g} m^2/s^2, dr = {a.dr:g} m")
    print("| kernel | h/dr | lattice | min eigenvalue of D (dr = 1) | k [pi/dr] | transverse share | e-folding rate at the bottom [1/s] |")
    print("|---|---|---|---|---|---|---|")
    for kern in kernels:
        for hr in ratios:
            for lat in LATTICES:
                r = lattice_stability(hr, kern, lat, a.nk)
                rate = growth_rate(r["min_eig"], p_over_rho, a.dr)
                k = "-" if r["min_eig"] >= 0 else f"({abs(r['k'][0]):.2f}, {abs(r['k'][1]):.2f})"
                tr = "-" if r["min_eig"] >= 0 else f"{r['transverse']:.2f}"
                print(f"| {kern} | {hr:g} | {lat} | {r['min_eig']:.4g} | {k} | {tr} | {rate:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
