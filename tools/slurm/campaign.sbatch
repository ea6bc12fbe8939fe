#!/usr/bin/env bash
# A seed campaign as a SLURM job array: each array task runs one shard of the seed range, and a
# final step merges the shards (byte-identical to running the whole range on one machine).
#
#   sbatch --array=0-15 tools/slurm/campaign.sbatch scenarios/string9.ron 1 1000 out/string9
#   # when the array has finished:
#   target/release/idcfd merge out/string9.part*.json --out out/string9.json
#
#SBATCH --job-name=idcfd-campaign
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
scenario="$1"; first="$2"; last="$3"; prefix="$4"
mkdir -p "$(dirname "$prefix")"
# --shard auto reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT.
exec target/release/idcfd campaign "$scenario" --seeds "${first}..${last}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard auto \
    --out "${prefix}.part${SLURM_ARRAY_TASK_ID}.json" --csv "${prefix}.part${SLURM_ARRAY_TASK_ID}.csv"
