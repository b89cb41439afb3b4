"""Python API overhead and batch scaling (a benchmark, not a test; docs/python.md, docs/benchmarks.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--quick]

1. n = 1000 (bench_scene, the same scene as bench_step), stepping driven three ways, interleaved in
   chunks over the same steps (two identical simulations stay in lockstep), CPU time per step:
     C++ loop      sim.step(k=K): one call, the loop in C++
     Python loop   for _ in range(K): sim.step()
     Python ctrl   per step: read positions and headings, step(controller=f) with f(sim) returning the
                   laws' (n, 2) commands (the user-controller path, same trajectory)
2. BatchSimulation, B members at n = 200: wall-clock throughput (member-steps/s) with 2 threads vs 1.
"""
import os
import sys
import time

import numpy as np

import flockbox

quick = "--quick" in sys.argv
N, K, CHUNKS = 1000, 20 if quick else 50, 3 if quick else 6


def cpu(f):
    t0 = time.process_time()
    f()
    return time.process_time() - t0


def laws(sim):
    # a Python controller returning the paper's commands of this step: the same trajectory as the
    # other two (tests/python/test_bind_simulation.py), so the three rows time the same steps
    return sim.nominal_commands


for filt in ("off", "flockbox"):
    sc = flockbox.load_scenario(flockbox.bench_scene(N, filt, 10**6))
    sims = {m: flockbox.Simulation(sc, trails=False) for m in ("C++ loop", "Python loop", "Python ctrl")}
    runs = {
        "C++ loop": lambda s: s.step(k=K),
        "Python loop": lambda s: [s.step() for _ in range(K)],
        "Python ctrl": lambda s: [(s.positions, s.headings, s.step(controller=laws)) for _ in range(K)],
    }
    best = {m: float("inf") for m in sims}
    for _ in range(CHUNKS):
        for m, s in sims.items():
            best[m] = min(best[m], cpu(lambda: runs[m](s)) / K)
    base = best["C++ loop"]
    print(f"n = {N}, filter {filt:8s} " + "  ".join(
        f"{m}: {best[m] * 1e3:7.3f} ms/step ({best[m] / base:5.3f}x)" for m in sims)
        + f"  [Python loop +{(best['Python loop'] - base) * 1e6:.0f} us/step]")

B, NB, KB = 4, 200, 100 if quick else 300
sc = flockbox.load_scenario(flockbox.bench_scene(NB, "flockbox", 10**6))
tput, cpu_per = {}, {}
for threads in (1, 2, 1, 2):
    batch = flockbox.BatchSimulation(sc, seeds=list(range(1, B + 1)), threads=threads)
    batch.step(k=5)
    t0, c0 = time.perf_counter(), time.process_time()
    batch.step(k=KB)
    wall, used = time.perf_counter() - t0, time.process_time() - c0
    tput[threads] = max(tput.get(threads, 0.0), B * KB / wall)
    cpu_per[threads] = min(cpu_per.get(threads, float("inf")), used / (B * KB))
print(f"BatchSimulation B = {B}, n = {NB}, flockbox: 1 thread {tput[1]:7.0f} member-steps/s "
      f"({cpu_per[1] * 1e3:.3f} ms CPU each), 2 threads {tput[2]:7.0f} member-steps/s ({cpu_per[2] * 1e3:.3f} ms CPU "
      f"each): {tput[2] / tput[1]:.2f}x; cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
