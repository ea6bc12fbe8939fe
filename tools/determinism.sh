#!/usr/bin/env bash
# Debug and release builds of idcfd give the same fingerprint, and two separate release processes
# give the same 100 case_b fingerprints (the in-process and child-process checks are tests:
# cargo test -p tests determinism).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
cargo build -q --bin idcfd
cargo build -q --release --bin idcfd
fp() { "$1" run scenarios/case_b.ron --until "$2" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["fingerprint"])'; }
d=$(fp target/debug/idcfd 300); r=$(fp target/release/idcfd 300)
echo "case_b to 300 s: debug $d, release $r"
[ "$d" = "$r" ] || { echo "debug and release differ"; exit 1; }
for k in 1 2; do
  target/release/idcfd campaign scenarios/case_b.ron --seeds 1..100 --jobs 2 --out "target/determinism-$k.json" 2>/dev/null
done
python3 - <<'PY'
import json
a, b = (json.load(open(f"target/determinism-{k}.json")) for k in (1, 2))
fa = [r["fingerprint"] for r in a["runs"]]
fb = [r["fingerprint"] for r in b["runs"]]
assert fa == fb, "two processes differ"
print(f"case_b seeds 1..100, two separate processes: {len(fa)} identical fingerprints, {len(set(fa))} distinct")
PY
