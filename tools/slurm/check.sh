#!/usr/bin/env bash
# The by-hand check of the job script on a real Slurm (tools/slurm/setup-single-node.sh makes one):
# a 4-shard array over a short campaign, one shard re-run alone, the merge compared byte for byte
# with the unsharded run. Not run by CI. Prints its key lines; exits non-zero on any difference.
#
#   tools/slurm/check.sh            # from anywhere; builds target/release/idcfd first
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
cargo build --release --quiet --bin idcfd
idcfd="$root/target/release/idcfd"
"$idcfd" --version
sinfo --version

work="$(mktemp -d /tmp/idcfd-slurm-check.XXXXXX)"
# string9 cut to 60 s: eight seeds take a few seconds.
sed 's/duration_s: 300.0/duration_s: 60.0/' scenarios/string9.ron >"$work/string9_60s.ron"
scenario="$work/string9_60s.ron"
job=tools/slurm/campaign.sbatch
echo "== unsharded: seeds 1..8"
"$idcfd" campaign "$scenario" --seeds 1..8 --jobs 2 --out "$work/whole.json" --csv "$work/whole.csv"

# --chdir puts the tasks' working directory in $work: the job script must find the binary from
# SLURM_SUBMIT_DIR (this checkout), not from the directory it runs in.
submit() { sbatch --wait --chdir="$work" --cpus-per-task=1 "$@"; }
echo "== sbatch --array=0-3 (4 shards)"
submit --array=0-3 "$job" "$scenario" 1 8 "$work/s9" 4
ls "$work"/s9.part*.json

echo "== shard 2 lost; re-run alone without SHARDS (must be refused)"
rm "$work/s9.part2.json" "$work/s9.part2.csv"
if submit --array=2 "$job" "$scenario" 1 8 "$work/s9"; then
    echo "FAIL: a one-task array without SHARDS was accepted" >&2
    exit 1
fi
grep -h "error:" "$work"/idcfd-campaign-*_2.out | tail -1

echo "== sbatch --array=2 with SHARDS 4"
submit --array=2 "$job" "$scenario" 1 8 "$work/s9" 4
grep -h "^campaign" "$work"/idcfd-campaign-*_*.out

echo "== merge"
"$idcfd" merge "$work"/s9.part{0,1,2,3}.json --out "$work/merged.json" --csv "$work/merged.csv"
cmp "$work/merged.json" "$work/whole.json"
cmp "$work/merged.csv" "$work/whole.csv"
echo "OK: merged JSON and CSV are byte-identical to the unsharded run ($(wc -c <"$work/whole.json") bytes, $work)"
