#!/usr/bin/env python3
"""Cuts a sweep of two varied paths down to one, for `idcfd plot`'s per-detector lines (drawn only
against one varied path): keeps the cells where PATH has VALUE and drops PATH from `vary`.

    python3 tools/bench/one_path.py SWEEP.json 'world.Airships.faults[0].vehicle=5' OUT.json

The cells keep their aggregates and runs as the sweep computed them. Python 3 standard library only.
"""
import json
import sys


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    path, value = sys.argv[2].split("=", 1)
    with open(sys.argv[1], encoding="utf-8") as f:
        sweep = json.load(f)
    if path not in [v["path"] for v in sweep["vary"]]:
        raise SystemExit(f"{path}: not a varied path of {sys.argv[1]}")
    keep = [c for c in sweep["cells"] if str(c["values"][path]) == value]
    if not keep:
        raise SystemExit(f"{path} = {value}: no such cell")
    for c in keep:
        del c["values"][path]
    sweep["cells"] = keep
    sweep["vary"] = [v for v in sweep["vary"] if v["path"] != path]
    with open(sys.argv[3], "w", encoding="utf-8") as f:
        json.dump(sweep, f)


if __name__ == "__main__":
    main()
