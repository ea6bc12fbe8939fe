"""The n_s table of the DNFD change test, computed the way ../shared/reference/checks/binom_check.py
does (exact binomial sums in Python floats), for the N_1 values of golden/ns_table.snap.

    python3 tools/checks/ns_table.py > golden/ns_table.binom_check.txt

tests/tests/it/detection.rs checks that the Rust table (models::detect::threshold::paper_ns)
prints the same lines.
"""
import math


def cdf(n, p, k):  # P(K <= k), K ~ Bin(n, p)
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(0, k + 1))


def ns_inside(n1, alpha, p_f):
    # largest n_s such that P(K_in < n_s) = cdf(n_s - 1) <= p_F; "changed" iff K_in < n_s
    best = 0
    for ns in range(0, n1 + 1):
        if (cdf(n1, alpha, ns - 1) <= p_f) if ns > 0 else True:
            best = ns
    return best


for n1 in (10, 25, 50, 100):
    for alpha in (0.9, 0.95, 0.99):
        for p_f in (1e-2, 1e-3, 1e-4):
            ns = ns_inside(n1, alpha, p_f)
            achieved = cdf(n1, alpha, ns - 1) if ns > 0 else 0.0
            print(f"N1={n1:3d} alpha={alpha:.2f} pF={p_f:.0e} n_s={ns:3d} p_s={ns / n1:.2f} P_F={achieved:.2e}")
