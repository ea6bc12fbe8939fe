"""The exact absolute rotation index of PH quintics, at 50 digits, for random and near-cusp data.

What it checks: models/src/ph/quintic.rs (`abs_rotation_index`, `select`; issue 19). The
absolute rotation index of a planar PH quintic r'(t) = w(t)^2 is (1/2 pi) of the integral of
|kappa| ds = |d theta|, theta = 2 arg w(t). Here it is computed two ways, in mpmath at 50 digits,
from the exact binary values of the double coefficients w0, w1, w2 that the file lists:
  A. by the closed form the Rust code uses: theta is monotone between the real roots of
     q(t) = Im(conj(w) w') (found by mpmath.polyroots), and on each piece it turns by twice the
     continuous change of arg w;
  B. independently, by tanh-sinh quadrature of |q(t)| / |w(t)|^2 (= |d arg w / dt|), split at the
     roots of q and at the minima of |w|^2 (where a near-cusp loop turns), divided by pi.
B runs on every 5th datum (600 of 3 000, slow); the script stops if A and B differ there by
more than 1e-25. It writes A.

The data, from a fixed seed (Python's random, Mersenne twister):
  - `random`: 1 500 Hermite data as in the Rust property test of quintic.rs (positions in
    [-100, 100]^2, headings in [-pi, pi], one tangent scale k in [0.5, 2.5]); the four formal
    solutions of each in double precision (cmath);
  - `cusp`: 1 500 Hermite data made from a quintic whose w passes within 10^-u (u uniform in
    [2, 9]) of zero at t* in [0.1, 0.9]: its end poses and end-derivative magnitudes, and again
    the four solutions in double precision (one of them is the near-cusp curve, with its loop).
The four candidates of one datum are four consecutive lines. One line each:
    kind datum w0.re w0.im w1.re w1.im w2.re w2.im index
(floats as Python's repr, which reads back to the same double).

    python3 tools/checks/ph_rotation_index.py > golden/ph_rotation_index.txt

Needs mpmath (pip install mpmath). tests/tests/it/ph.rs
(`the_rotation_index_matches_the_50_digit_one_and_selection_never_loops`) reads the file, computes
the index of every line in Rust and asserts the agreement and the choice of `select`.
"""
import cmath
import math
import random
import sys

import mpmath as mp

from ph_check import hermite_solutions

mp.mp.dps = 50

def mpc(z):
    return mp.mpc(mp.mpf(z.real), mp.mpf(z.imag))


def power_basis(w):
    w0, w1, w2 = (mpc(z) for z in w)
    return w0, 2 * (w1 - w0), w0 - 2 * w1 + w2


def w_at(abc, t):
    a, b, c = abc
    return a + b * t + c * t * t


def q_coeffs(abc):
    a, b, c = abc
    return (mp.im(mp.conj(a) * b), 2 * mp.im(mp.conj(a) * c), mp.im(mp.conj(b) * c))


def real_roots_in_01(coeffs_low_first):
    """Real roots in (0, 1) of the polynomial with these coefficients (constant term first)."""
    c = list(coeffs_low_first)
    while c and c[-1] == 0:
        c.pop()
    if len(c) <= 1:
        return []
    roots = mp.polyroots(list(reversed(c)), maxsteps=200, extraprec=200)
    out = []
    for r in roots:
        r = mp.mpc(r)
        if abs(mp.im(r)) <= mp.mpf(10) ** (-40) * (1 + abs(r)) and 0 < mp.re(r) < 1:
            out.append(mp.re(r))
    return sorted(out)


def index_closed_form(w):
    abc = power_basis(w)
    q0, q1, q2 = q_coeffs(abc)
    cuts = [mp.mpf(0)] + real_roots_in_01([q0, q1, q2]) + [mp.mpf(1)]
    total = mp.mpf(0)
    for ta, tb in zip(cuts, cuts[1:]):
        mid = (ta + tb) / 2
        sign = q0 + mid * (q1 + mid * q2)
        d = mp.arg(w_at(abc, tb) * mp.conj(w_at(abc, ta)))
        if sign > 0 and d < 0:
            d += 2 * mp.pi
        elif sign < 0 and d > 0:
            d -= 2 * mp.pi
        total += abs(d)
    return total / mp.pi


def index_quadrature(w):
    abc = power_basis(w)
    a, b, c = abc
    q0, q1, q2 = q_coeffs(abc)
    # |w|^2 = |a|^2 + 2 Re(a conj b) t + (|b|^2 + 2 Re(a conj c)) t^2 + 2 Re(b conj c) t^3 + |c|^2 t^4.
    n1 = 2 * mp.re(a * mp.conj(b))
    n2 = abs(b) ** 2 + 2 * mp.re(a * mp.conj(c))
    n3 = 2 * mp.re(b * mp.conj(c))
    n4 = abs(c) ** 2
    minima = real_roots_in_01([n1, 2 * n2, 3 * n3, 4 * n4])
    cuts = sorted(set([mp.mpf(0), mp.mpf(1)] + real_roots_in_01([q0, q1, q2]) + minima))

    def f(t):
        return abs(q0 + t * (q1 + t * q2)) / abs(w_at(abc, t)) ** 2

    return mp.quad(f, cuts, maxdegree=12) / mp.pi


def pose_pair(rng):
    p0 = complex(rng.uniform(-100, 100), rng.uniform(-100, 100))
    p5 = complex(rng.uniform(-100, 100), rng.uniform(-100, 100))
    return p0, rng.uniform(-math.pi, math.pi), p5, rng.uniform(-math.pi, math.pi)


def random_datum(rng):
    while True:
        p0, h0, p5, h5 = pose_pair(rng)
        chord = abs(p5 - p0)
        if chord > 1e-3:
            break
    k = rng.uniform(0.5, 2.5)
    return hermite_solutions(p0, k * chord * cmath.exp(1j * h0), p5, k * chord * cmath.exp(1j * h5))


def cusp_datum(rng):
    w0 = cmath.rect(rng.uniform(1, 10), rng.uniform(-math.pi, math.pi))
    w2 = cmath.rect(rng.uniform(1, 10), rng.uniform(-math.pi, math.pi))
    t = rng.uniform(0.1, 0.9)
    s = 1 - t
    eps = cmath.rect(10 ** -rng.uniform(2, 9), rng.uniform(-math.pi, math.pi))
    w1 = (eps - w0 * s * s - w2 * t * t) / (2 * s * t)
    p0 = complex(rng.uniform(-100, 100), rng.uniform(-100, 100))
    p5 = p0 + (w0 * w0 + w0 * w1 + (2 * w1 * w1 + w0 * w2) / 3 + w1 * w2 + w2 * w2) / 5
    return hermite_solutions(p0, w0 * w0, p5, w2 * w2)


def main():
    rng = random.Random(19)
    data = [("random", random_datum(rng)) for _ in range(1500)]
    data += [("cusp", cusp_datum(rng)) for _ in range(1500)]
    worst = 0.0
    for i, (kind, sols) in enumerate(data):
        for w in sols:
            exact = index_closed_form(w)
            # The quadrature is slow (about 0.1 s a curve): on every 5th datum.
            if i % 5 == 0:
                quad = index_quadrature(w)
                gap = abs(exact - quad)
                worst = max(worst, float(gap))
                if gap > mp.mpf(10) ** -25:
                    sys.exit(f"datum {i}: closed form {exact} and quadrature {quad} differ")
            nums = " ".join(repr(x) for z in w for x in (z.real, z.imag))
            print(f"{kind} {i} {nums} {mp.nstr(exact, 30, min_fixed=-5, max_fixed=5)}")
    print(f"closed form against quadrature: largest gap {worst:.1e}", file=sys.stderr)


if __name__ == "__main__":
    main()
