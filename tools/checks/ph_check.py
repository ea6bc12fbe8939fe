"""An independent check of the planar PH quintic Hermite construction (Farouki & Neff 1995).

What it checks: docs/model-reference.md §4.1-4.2. For the worked example of §4.2 (start pose
(0, 0) heading 0, end pose (10, 5) heading 90 degrees, both tangent magnitudes 1.2 x chord) it
builds the four formal interpolants w0, w1, w2 and, for each, prints on one line:
  - the errors of the end position and of the two end derivatives (all near 1e-15);
  - the closed-form arc length S = (sigma0 + ... + sigma4)/5 and a 20 000-chord polyline length
    (equal to 1e-5);
  - the absolute rotation index (1/2 pi) sum |delta arg r'| and max |kappa| over 1001 samples.
The kept interpolant (first line, 0.251 and 0.2416, length 12.5624) has the smallest rotation
index and the smallest max |kappa|; two of the others are shorter (12.0914), so length cannot
choose.

    python3 tools/checks/ph_check.py

Standard library only. Cross-checks models/src/ph/quintic.rs (`hermite_solutions`, `hermite`,
`length`, `curvature_max`, `abs_rotation_index`): the unit test
`the_worked_example_of_model_reference_4_2` there and `path_reproduces_the_worked_example_of_model_reference_4_2`
(tests/tests/it/cli.rs, `idcfd path --waypoints "0,0,0;10,5,90" --tangent-scale 1.2 --json`)
pin the same three figures. tools/checks/ph_k_sweep.py imports this file.
"""
import cmath
import math


def bernstein(coeffs, t):
    """Value at t of the Bernstein polynomial with these coefficients."""
    n = len(coeffs) - 1
    return sum(c * math.comb(n, k) * (1 - t) ** (n - k) * t**k for k, c in enumerate(coeffs))


def hermite_solutions(p0, d0, p5, d5):
    """The four (w0, w1, w2) whose quintic runs from p0 to p5 with r'(0) = d0 and r'(1) = d5."""
    out = []
    for s0 in (1, -1):
        for s2 in (1, -1):
            w0 = s0 * cmath.sqrt(d0)
            w2 = s2 * cmath.sqrt(d5)
            w1 = -0.75 * (w0 + w2) + 0.25 * cmath.sqrt(120 * (p5 - p0) - 15 * (d0 + d5) + 10 * w0 * w2)
            out.append((w0, w1, w2))
    return out


def control_points(p0, w):
    """The six Bezier control points of the quintic r(t) with r' = w(t)^2."""
    w0, w1, w2 = w
    steps = [w0 * w0 / 5, w0 * w1 / 5, (2 * w1 * w1 + w0 * w2) / 15, w1 * w2 / 5, w2 * w2 / 5]
    points = [p0]
    for step in steps:
        points.append(points[-1] + step)
    return points


def w_at(w, t):
    w0, w1, w2 = w
    return w0 * (1 - t) ** 2 + 2 * w1 * (1 - t) * t + w2 * t * t


def dw_at(w, t):
    w0, w1, w2 = w
    return 2 * (w1 - w0) * (1 - t) + 2 * (w2 - w1) * t


def speed_coeffs(w):
    """Bernstein coefficients (degree 4) of the parametric speed sigma(t) = |w(t)|^2."""
    w0, w1, w2 = w
    return [
        abs(w0) ** 2,
        (w0 * w1.conjugate()).real,
        (2 * abs(w1) ** 2 + (w0 * w2.conjugate()).real) / 3,
        (w1 * w2.conjugate()).real,
        abs(w2) ** 2,
    ]


def arc_length_coeffs(w):
    """Bernstein coefficients (degree 5) of s(t); the last one is the total length."""
    s = [0.0]
    for sigma in speed_coeffs(w):
        s.append(s[-1] + sigma / 5)
    return s


def curvature(w, t):
    """Signed curvature 2 (u v' - u' v) / (u^2 + v^2)^2, left turns positive."""
    ww, dw = w_at(w, t), dw_at(w, t)
    u, v, du, dv = ww.real, ww.imag, dw.real, dw.imag
    return 2 * (u * dv - du * v) / (u * u + v * v) ** 2


def polyline_length(points, n=20000):
    total, prev = 0.0, bernstein(points, 0)
    for i in range(1, n + 1):
        here = bernstein(points, i / n)
        total += abs(here - prev)
        prev = here
    return total


def abs_rotation_index(w, n=4000):
    """(1/2 pi) times the total absolute turning of the tangent r' = w^2 over n steps."""
    total, prev = 0.0, cmath.phase(w_at(w, 0) ** 2)
    for i in range(1, n + 1):
        a = cmath.phase(w_at(w, i / n) ** 2)
        total += abs((a - prev + math.pi) % (2 * math.pi) - math.pi)
        prev = a
    return total / (2 * math.pi)


def main():
    p0, p5 = 0 + 0j, 10 + 5j
    scale = 1.2 * abs(p5 - p0)
    d0, d5 = scale * cmath.exp(0j), scale * cmath.exp(1j * math.pi / 2)
    for w in hermite_solutions(p0, d0, p5, d5):
        points = control_points(p0, w)
        errors = (abs(points[5] - p5), abs(5 * (points[1] - points[0]) - d0), abs(5 * (points[5] - points[4]) - d5))
        kappa_max = max(abs(curvature(w, i / 1000)) for i in range(1001))
        print(
            "end errors %.2e %.2e %.2e | length %.5f, polyline %.5f | abs rotation index %.3f | max|kappa| %.4f"
            % (*errors, arc_length_coeffs(w)[5], polyline_length(points), abs_rotation_index(w), kappa_max)
        )


if __name__ == "__main__":
    main()
