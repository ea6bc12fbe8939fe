#!/usr/bin/env bash
# PHOLD side by side: idcfd's engine, a bare BinaryHeap loop, nexosim (global scheduler and
# ports) and SimPy (callbacks and processes), on one configuration, in one session.
#
#   tools/peers/run.sh                       # 1000 LPs x 10 events = 10 000 pending, 1e6 events
#   LPS=1000 INIT=1000 EVENTS=2000000 tools/peers/run.sh    # 1 000 000 pending
#
# It builds what it runs: idcfd (release), the nexosim peer (its own Cargo project here, outside
# the workspace) and a Python venv with SimPy (tools/peers/.venv). Prints every rate and its
# ratio to the bare heap and to the idcfd engine.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
LPS="${LPS:-1000}" INIT="${INIT:-10}" REMOTE="${REMOTE:-0.9}" EVENTS="${EVENTS:-1000000}" SEED="${SEED:-42}"
REPS="${REPS:-3}"
args=(--lps "$LPS" --init "$INIT" --remote "$REMOTE" --events "$EVENTS" --seed "$SEED")

echo "building idcfd and the nexosim peer..." >&2
(cd "$root" && cargo build --release -q -p tools)
(cd "$here" && cargo build --release -q)
if [ ! -x "$here/.venv/bin/python" ]; then
    echo "making the SimPy venv..." >&2
    python3 -m venv "$here/.venv"
    "$here/.venv/bin/pip" install -q -r "$here/requirements.txt"
fi

# value KEY LINE: the value of KEY=... in a key=value line
value() { tr ' ' '\n' <<<"$2" | sed -n "s/^$1=//p"; }
# median of numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

line=$("$root/target/release/idcfd" bench phold "${args[@]}" --reps "$REPS" 2>/dev/null | tail -n 1)
engine=$(value engine_ev_per_s "$line")
heap=$(value heap_ev_per_s "$line")

declare -A rate
for form in global ports; do
    rate["nexosim/$form"]=$(for _ in $(seq "$REPS"); do
        value ev_per_s "$("$here/target/release/phold-nexosim" "${args[@]}" --form "$form")"
    done | median)
done
for form in callbacks processes; do
    rate["simpy/$form"]=$(for _ in $(seq "$REPS"); do
        value ev_per_s "$("$here/.venv/bin/python" "$here/phold_simpy.py" "${args[@]}" --form "$form")"
    done | median)
done

echo "PHOLD lps=$LPS init=$INIT (pending $((LPS * INIT))) remote=$REMOTE events=$EVENTS seed=$SEED, median of $REPS"
printf '%-22s %14s %10s %10s\n' "kernel" "events/s" "vs heap" "vs idcfd"
row() { awk -v k="$1" -v r="$2" -v h="$heap" -v e="$engine" 'BEGIN { printf "%-22s %14.0f %10.3f %10.3f\n", k, r, r / h, r / e }'; }
row "bare BinaryHeap" "$heap"
row "idcfd engine" "$engine"
for k in nexosim/global nexosim/ports simpy/callbacks simpy/processes; do
    row "$k" "${rate[$k]}"
done
