"""PHOLD on SimPy, in two forms, printing key=value lines for tools/peers/run.sh.

- callbacks: each event is a bare `env.timeout(dt)` with a callback that handles it (SimPy's
  fastest style, no generator per event);
- processes: each event in flight is a generator process that sleeps dt, handles the event and
  starts the next one (SimPy's idiomatic style: `yield env.timeout(dt)`).

Random numbers: Python's `random.Random(seed)` per LP (Mersenne Twister, `expovariate`), not
the engine's ChaCha streams, so the event sequence differs from ours while the workload (N LPs,
E events each, remote fraction r, Exp(1) increments) is the same. SimPy time is float seconds.
The run covers `events / (lps * init)` simulated seconds; the rate is the count handled over
wall time.
"""

import argparse
import random
import time

import simpy


def run_callbacks(lps, init, remote, events, seed):
    env = simpy.Environment()
    rngs = [random.Random(seed * 1_000_003 + i) for i in range(lps)]
    handled = [0]

    def handle(lp):
        def cb(_event):
            handled[0] += 1
            rng = rngs[lp]
            target = rng.randrange(lps) if rng.random() < remote else lp
            env.timeout(rng.expovariate(1.0)).callbacks.append(handle(target))

        return cb

    for lp in range(lps):
        for _ in range(init):
            env.timeout(rngs[lp].expovariate(1.0)).callbacks.append(handle(lp))
    start = time.perf_counter()
    env.run(until=events / (lps * init))
    return handled[0], time.perf_counter() - start


def run_processes(lps, init, remote, events, seed):
    env = simpy.Environment()
    rngs = [random.Random(seed * 1_000_003 + i) for i in range(lps)]
    handled = [0]

    def hold(lp, dt):
        yield env.timeout(dt)
        handled[0] += 1
        rng = rngs[lp]
        target = rng.randrange(lps) if rng.random() < remote else lp
        env.process(hold(target, rng.expovariate(1.0)))

    for lp in range(lps):
        for _ in range(init):
            env.process(hold(lp, rngs[lp].expovariate(1.0)))
    start = time.perf_counter()
    env.run(until=events / (lps * init))
    return handled[0], time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lps", type=int, default=1000)
    ap.add_argument("--init", type=int, default=10)
    ap.add_argument("--remote", type=float, default=0.9)
    ap.add_argument("--events", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=42)
    ap.add_argument("--form", choices=["callbacks", "processes"], default="callbacks")
    a = ap.parse_args()
    run = run_callbacks if a.form == "callbacks" else run_processes
    handled, wall = run(a.lps, a.init, a.remote, a.events, a.seed)
    print(
        f"simpy form={a.form} lps={a.lps} init={a.init} remote={a.remote} "
        f"events={handled} ev_per_s={handled / wall:.0f}"
    )


if __name__ == "__main__":
    main()
