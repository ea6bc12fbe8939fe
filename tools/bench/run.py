#!/usr/bin/env python3
"""Runs the documented sweep of every benchmark family (scenarios/bench/*.ron) into an output folder.

Each file's header holds its `idcfd sweep` command after the line `// The sweep:`; this script runs
that command with the given binary, writing FAMILY.json and FAMILY.csv into OUT (the sweep's own
--out and --csv names, placed in OUT). Usage, from the workspace root:

    python3 tools/bench/run.py target/release/idcfd out/bench [FAMILY ...]

Python 3 standard library only. The outputs are large: keep them out of git (/out is ignored).
"""
import os
import shlex
import subprocess
import sys
import time


def documented_command(path):
    """The sweep command of a benchmark file's header, as a list of arguments after `idcfd`."""
    lines = open(path, encoding="utf-8").read().splitlines()
    start = lines.index("// The sweep:") + 1
    parts = []
    for line in lines[start:]:
        if not line.startswith("//"):
            break
        parts.append(line[2:].strip().rstrip("\\"))
    words = shlex.split(" ".join(parts))
    if words[0] != "idcfd":
        raise SystemExit(f"{path}: the sweep command does not start with idcfd")
    return words[1:]


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    binary, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    folder = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios", "bench")
    names = sys.argv[3:] or sorted(f[:-4] for f in os.listdir(folder) if f.endswith(".ron"))
    for name in names:
        args = documented_command(os.path.join(folder, name + ".ron"))
        for flag in ("--out", "--csv"):
            i = args.index(flag)
            args[i + 1] = os.path.join(out, args[i + 1])
        began = time.monotonic()
        subprocess.run([binary] + args, check=True)
        print(f"{name}: {time.monotonic() - began:.1f} s wall", flush=True)


if __name__ == "__main__":
    main()
