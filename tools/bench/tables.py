#!/usr/bin/env python3
"""Turns an `idcfd sweep` output (JSON) into the markdown table of docs/detection-benchmark.md.

One row per (cell, faulty vehicle). Usage:

    python3 tools/bench/tables.py [--detectors CHI2,PROXIMITY] SWEEP.json [SWEEP.json ...]
    python3 tools/bench/tables.py --doc docs/detection-benchmark.md out/bench

The first prints one table per file (preceded by a `#### FILE` line when given several); the
second rewrites every table of the document between `<!-- table: FAMILY -->` and
`<!-- end table -->` from out/bench/FAMILY.json, leaving the prose alone. Python 3 standard library
only.

Columns (docs/aggregate.md defines the aggregate's fields):
- "detected": `detection.faults.by_vehicle[].detected`, the vehicle's runs with a detection after its
  onset, by any detector (DAFD, DNFD or the proximity check), with the exact 95 % interval;
- "DAFD", "DNFD" (or the names given to `--detectors`, such as a user's detector, docs/writing-a-detector.md):
  runs in which that detector (from any monitor) named the vehicle at or after its
  first onset, with the exact 95 % interval: counted from the runs' detections, since the aggregate's
  `true_detections` splits them by monitor (the script checks that it agrees where only one monitor
  detected);
- "first": `first_detector`, which detector made the first detection, in how many runs;
- "delay": `delay_s_median` / `delay_s_p90` of those first detections, s from the onset;
- per cell (on its first row): `runs_naming_healthy`, `runs_expelling_healthy`, healthy vehicles
  expelled per run (the mean, then `healthy_expelled_runs`: element k = runs expelling exactly k),
  `vehicles_lost_mean` and `min_separation_m_min` (the closest approach of healthy vehicles over the
  cell's runs, m; the simulator reports no collisions as such).
"""
import json
import math
import re
import sys


def binomial_cdf(k, n, p):
    """P(X ≤ k) for X ~ Binomial(n, p)."""
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k + 1))


def clopper_pearson(k, n):
    """The exact two-sided 95 % interval of k successes in n trials (as the aggregate computes it)."""
    def solve(f):
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = (lo + hi) / 2
            if f(mid):
                lo = mid
            else:
                hi = mid
        return (lo + hi) / 2
    low = 0.0 if k == 0 else solve(lambda p: 1 - binomial_cdf(k - 1, n, p) < 0.025)
    high = 1.0 if k == n else solve(lambda p: binomial_cdf(k, n, p) > 0.025)
    return low, high


def fmt_interval(lo, hi):
    def one(x):
        return "0" if x == 0 else "1" if x == 1 else f"{x:.3f}" if x < 0.01 else f"{x:.2f}"
    return f"[{one(lo)}, {one(hi)}]"


def fmt_rate(rate):
    return f"{rate['count']}/{rate['of']} {fmt_interval(*rate['ci95'])}" if rate["of"] else "–"


def fmt_count(k, n):
    return f"{k}/{n} {fmt_interval(*clopper_pearson(k, n))}" if n else "–"


def fmt_s(x):
    return "–" if x is None else f"{x:.1f}"


def short(path):
    return path.removeprefix("world.Airships.")


def by_detector(runs, vehicle):
    """Per detector, the runs in which it named `vehicle` at or after its first onset; and the runs."""
    named, faulty = {}, 0
    for run in runs:
        onsets = [f["onset_s"] for f in run["faults"] if f["vehicle"] == vehicle]
        if not onsets:
            continue
        faulty += 1
        seen = {d["detector"] for d in run["detections"]
                if d["suspect"] == vehicle and d["time_s"] >= min(onsets)}
        for detector in seen:
            named[detector] = named.get(detector, 0) + 1
    return named, faulty


def check_against_aggregate(detection, vehicle, named):
    """Where one monitor alone detected `vehicle` with a detector, its row must give the same count."""
    for detector, count in named.items():
        rows = [r for r in detection["true_detections"]
                if r["detector"] == detector and r["suspect"] == vehicle]
        if len(rows) == 1 and rows[0]["runs_detected"] != count:
            raise SystemExit(f"{detector} on {vehicle}: {count} runs here, {rows[0]['runs_detected']} in the aggregate")


def table(sweep, detectors=("DAFD", "DNFD")):
    head = ["cell", "faulty", "detected", *detectors, "first", "delay median / p90 s",
            "runs naming healthy", "runs expelling healthy", "healthy expelled per run",
            "lost per run", "min sep. m"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for cell in sweep["cells"]:
        # In the grid's order (the first --vary first), not the JSON object's sorted keys.
        label = ", ".join(f"{short(v['path'])} = {cell['values'][v['path']]}" for v in sweep["vary"])
        agg = cell["aggregate"]
        det = agg["detection"]
        dist = det["healthy_expelled_runs"]
        mean = sum(k * n for k, n in enumerate(dist)) / max(1, sum(dist))
        per_cell = [fmt_rate(det["runs_naming_healthy"]), fmt_rate(det["runs_expelling_healthy"]),
                    f"{mean:.2f} {dist}", f"{agg['vehicles_lost_mean']:.2f}",
                    "–" if agg["min_separation_m_min"] is None else f"{agg['min_separation_m_min']:.2f}"]
        rows = det["faults"]["by_vehicle"] or [None]
        for i, v in enumerate(rows):
            if v is None:
                cols = [label, "none", "–", *["–"] * len(detectors), "–", "–"]
            else:
                named, faulty = by_detector(cell["runs"], v["vehicle"])
                check_against_aggregate(det, v["vehicle"], named)
                first = ", ".join(f"{d} {n}" for d, n in sorted(v["first_detector"].items())) or "–"
                cols = [label if i == 0 else "", str(v["vehicle"]), fmt_rate(v["detected"]),
                        *[fmt_count(named.get(d, 0), faulty) for d in detectors],
                        first, f"{fmt_s(v['delay_s_median'])} / {fmt_s(v['delay_s_p90'])}"]
            cols += per_cell if i == 0 else [""] * len(per_cell)
            lines.append("| " + " | ".join(cols) + " |")
    return "\n".join(lines)


def fill_doc(doc, folder):
    """Replaces every table between the lines `<!-- table: FAMILY -->` and `<!-- end table -->` of
    `doc` with the table of FOLDER/FAMILY.json, leaving the prose alone."""
    text = open(doc, encoding="utf-8").read()

    def filled(m):
        with open(f"{folder}/{m.group(1)}.json", encoding="utf-8") as f:
            return f"<!-- table: {m.group(1)} -->\n{table(json.load(f))}\n<!-- end table -->"

    text = re.sub(r"^<!-- table: (\S+) -->\n(?:.*\n)*?<!-- end table -->", filled, text, flags=re.M)
    with open(doc, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    if sys.argv[1] == "--doc":
        fill_doc(sys.argv[2], sys.argv[3])
        return
    args, detectors = sys.argv[1:], ("DAFD", "DNFD")
    if args[0] == "--detectors":
        detectors, args = tuple(args[1].split(",")), args[2:]
    for i, path in enumerate(args):
        if len(args) > 1:
            print(("\n" if i else "") + f"#### {path}\n")
        with open(path, encoding="utf-8") as f:
            print(table(json.load(f), detectors))


if __name__ == "__main__":
    main()
