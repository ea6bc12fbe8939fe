#!/usr/bin/env bash
# A seed campaign as a Slurm job array: array task I runs shard I of SHARDS of the seed range, and
# `idcfd merge` joins the parts (byte-identical to running the whole range on one machine).
#
#   sbatch --array=0-15 tools/slurm/campaign.sbatch scenarios/string9.ron 1 1000 out/string9 16
#   sbatch --array=3 tools/slurm/campaign.sbatch scenarios/string9.ron 1 1000 out/string9 16  # re-run shard 3
#   # when the array has finished:
#   target/release/idcfd merge out/string9.part*.json --out out/string9.json --csv out/string9.csv
#
# Arguments: SCENARIO FIRST LAST PREFIX [SHARDS]. SHARDS is the campaign's shard count; give it always
# (without it the count is the array's, which is right only for a whole array numbered 0..N-1, and
# idcfd refuses anything else). Array tasks are shards by number, so number the array from 0.
# Each task resumes its own journal (PREFIX.partI.json.runs.jsonl), so a task that was killed,
# pre-empted or requeued keeps the runs it finished.
#
# The binary: $IDCFD if set, else target/release/idcfd under the directory sbatch was called from
# ($SLURM_SUBMIT_DIR), else under the checkout holding this script when it is run by hand (sbatch
# runs a copy of the script from its spool directory, so its own location says nothing there).
#SBATCH --job-name=idcfd-campaign
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
if [ $# -lt 4 ] || [ $# -gt 5 ]; then
    echo "usage: sbatch --array=0-N campaign.sbatch SCENARIO FIRST LAST PREFIX [SHARDS]" >&2
    exit 2
fi
scenario="$1"; first="$2"; last="$3"; prefix="$4"; shards="${5:-}"
: "${SLURM_ARRAY_TASK_ID:?not in a job array: submit with sbatch --array=0-N}"

idcfd="${IDCFD:-}"
if [ -z "$idcfd" ]; then
    for root in "${SLURM_SUBMIT_DIR:-}" "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"; do
        if [ -n "$root" ] && [ -x "$root/target/release/idcfd" ]; then
            idcfd="$root/target/release/idcfd"
            break
        fi
    done
fi
if [ -z "$idcfd" ] || [ ! -x "$idcfd" ]; then
    echo "campaign.sbatch: no idcfd binary: set IDCFD, or build target/release/idcfd (cargo build --release)" \
        "in the directory you submit from (${SLURM_SUBMIT_DIR:-unset})" >&2
    exit 1
fi

mkdir -p "$(dirname "$prefix")"
part="${prefix}.part${SLURM_ARRAY_TASK_ID}"
# --shard auto reads SLURM_ARRAY_TASK_ID (and, without --shards, the array's count and bounds).
exec "$idcfd" campaign "$scenario" --seeds "${first}..${last}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard auto ${shards:+--shards "$shards"} --resume \
    --out "${part}.json" --csv "${part}.csv"
