"""The n_s table of the DNFD change test, for the N_1 values of the Rust table.

What it checks: the paper's binomial threshold of eqs. (13)-(14) in the reading of
docs/model-reference.md §5.3 (largest n_s with P(K <= n_s - 1) <= p_F, K ~ Binomial(N_1, alpha)),
computed by tools/checks/binom_check.py's functions (exact sums in Python floats), for
N_1 in {10, 25, 50, 100}, alpha in {0.9, 0.95, 0.99}, p_F in {1e-2, 1e-3, 1e-4}. One line each:
N_1, alpha, p_F, n_s, p_s = n_s/N_1 and the P_F that n_s achieves.

    python3 tools/checks/ns_table.py > golden/ns_table.binom_check.txt

Standard library only. tests/tests/it/detection.rs (`the_ns_table_matches_ns_table_py_and_is_pinned`)
checks that the Rust table (models::detect::threshold::paper_ns, paper_pf) prints the same lines.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from binom_check import cdf, ns_inside  # noqa: E402

for n1 in (10, 25, 50, 100):
    for alpha in (0.9, 0.95, 0.99):
        for p_f in (1e-2, 1e-3, 1e-4):
            ns = ns_inside(n1, alpha, p_f)
            achieved = cdf(n1, alpha, ns - 1) if ns > 0 else 0.0
            print(f"N1={n1:3d} alpha={alpha:.2f} pF={p_f:.0e} n_s={ns:3d} p_s={ns / n1:.2f} P_F={achieved:.2e}")
