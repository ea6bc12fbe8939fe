"""The binomial threshold n_s of the DNFD change test, read two ways, and why they agree.

What it checks: docs/model-reference.md §5.3. The paper's eqs. (13)-(14) bound an upper binomial
tail by p_F. Read with alpha = P(a test sample lies inside the band) and "changed" iff fewer than
n_s of the N_1 samples are inside, the threshold is the largest n_s with P(K_in <= n_s - 1) <= p_F.
Read literally (alpha as the probability of lying *outside*, "changed" iff at least m_s samples
are outside), it is the smallest m_s with P(K_out >= m_s) <= p_F. The two are the same test:
m_s = N_1 - n_s + 1 on every line. The script prints one line per (N_1, alpha, p_F) and ends with
the number of lines on which the two readings disagree (0 expected; exit status 1 otherwise).

    python3 tools/checks/binom_check.py

Standard library only (exact sums in Python floats). Cross-checks models/src/detect/threshold.rs
(`paper_ns`, `paper_pf`): tools/checks/ns_table.py prints the same n_s for the N_1 of the Rust
table, pinned in golden/ns_table.binom_check.txt and compared by the test
`the_ns_table_matches_ns_table_py_and_is_pinned` (tests/tests/it/detection.rs).
"""
import math
import sys


def pmf(n, p, k):
    """P(K = k) for K ~ Binomial(n, p)."""
    return math.comb(n, k) * p**k * (1 - p) ** (n - k)


def cdf(n, p, k):
    """P(K <= k) for K ~ Binomial(n, p); 0 for k < 0."""
    return sum(pmf(n, p, i) for i in range(0, k + 1))


def upper_tail(n, p, k):
    """P(K >= k) for K ~ Binomial(n, p)."""
    return sum(pmf(n, p, i) for i in range(k, n + 1))


def ns_inside(n1, alpha, p_f):
    """Largest n_s in 0..N_1 with P(K_in <= n_s - 1) <= p_F ("changed" iff K_in < n_s).

    n_s = 0 never declares a change and always qualifies."""
    best = 0
    for ns in range(1, n1 + 1):
        if cdf(n1, alpha, ns - 1) <= p_f:
            best = ns
    return best


def ms_outside(n1, alpha, p_f):
    """Smallest m_s with P(K_out >= m_s) <= p_F, K_out ~ Binomial(N_1, 1 - alpha): eq. (14) as printed."""
    for m in range(0, n1 + 2):
        if upper_tail(n1, 1 - alpha, m) <= p_f:
            return m
    return n1 + 1


def main():
    disagreements = 0
    for n1 in (10, 20, 25, 50, 100):
        for alpha in (0.9, 0.95, 0.99):
            for p_f in (1e-2, 1e-3, 1e-4):
                ns = ns_inside(n1, alpha, p_f)
                ms = ms_outside(n1, alpha, p_f)
                achieved = cdf(n1, alpha, ns - 1)
                same = ms == n1 - ns + 1
                disagreements += not same
                print(
                    f"N1={n1:3d} alpha={alpha:.2f} pF={p_f:.0e}: n_s={ns:3d} p_s={ns / n1:.2f} "
                    f"P_F={achieved:.2e} | m_s={ms:3d} N1-n_s+1={n1 - ns + 1:3d} {'same' if same else 'DIFFERENT'}"
                )
    print(f"readings that disagree: {disagreements}")
    return 1 if disagreements else 0


if __name__ == "__main__":
    sys.exit(main())
