"""How the PH tangent magnitude k (|r'| = k x chord at both ends) shapes a segment's curvature.

What it checks: docs/model-reference.md §4.3 and decision A15. For four pose pairs (a 90 degree
corner over a 10 m x 10 m offset, a 10 m straight, a 10 m x 4 m lane change, a 180 degree U-turn
over 10 m), and k in {0.5, 0.75, 1, 1.25, 1.5, 2}, it keeps the interpolant of smallest absolute
rotation index (tools/checks/ph_check.py) and prints its length, max |kappa| (401 samples) and the
smallest turn radius 1/max|kappa|. The corner is smoothest at k = 1.25 (R_min 8.99 m), the lane
change near 1.5, the U-turn wants k = 2 or more; the straight is exact for every k.

    python3 tools/checks/ph_k_sweep.py

Standard library only; run from anywhere (it finds ph_check.py beside itself). Cross-checks the
tangent tuning of models/src/ph/path.rs (`TANGENT_SCALES`, `Tangents::Tuned`: the k of 0.5, 0.55,
..., 2.5 with the smallest max |kappa|) and `Tangents::Fixed(1.25)`, the default scale. No test
pins these figures; compare by hand, for example the corner at k = 1.25:
`idcfd path --waypoints "0,0,0;10,10,90" --tangent-scale 1.25 --json` (kappa_peak_per_m 0.1112).
"""
import cmath
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ph_check import abs_rotation_index, arc_length_coeffs, curvature, hermite_solutions  # noqa: E402

CASES = {
    "90deg corner": (0.0, math.pi / 2, 10 + 10j),
    "straight": (0.0, 0.0, 10 + 0j),
    "lane change": (0.0, 0.0, 10 + 4j),
    "180 U-turn": (0.0, math.pi, 0 + 10j),
}


def kept(p0, heading0, p5, heading5, k):
    """Length and max |kappa| of the minimum-rotation interpolant at tangent scale k."""
    chord = abs(p5 - p0)
    d0, d5 = k * chord * cmath.exp(1j * heading0), k * chord * cmath.exp(1j * heading5)
    w = min(hermite_solutions(p0, d0, p5, d5), key=lambda w: abs_rotation_index(w, 800))
    kappa_max = max(abs(curvature(w, i / 400)) for i in range(401))
    return arc_length_coeffs(w)[5], kappa_max


def main():
    for name, (heading0, heading5, p5) in CASES.items():
        print(name)
        for k in (0.5, 0.75, 1.0, 1.25, 1.5, 2.0):
            length, kappa_max = kept(0j, heading0, p5, heading5, k)
            radius = 1 / kappa_max if kappa_max > 1e-9 else float("inf")
            print(f"  k={k:4.2f}  length={length:7.3f}  kappa_max={kappa_max:7.4f}  Rmin={radius:7.3f}")


if __name__ == "__main__":
    main()
