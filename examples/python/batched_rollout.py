"""A batched rollout with the Gymnasium-style API: 8 seeds stepped together in C++ on 2 threads.

The policy is a hand-written gradient climber for every agent (not the paper's flocking laws); the
scenario's flockbox filter keeps the crowd at the source collision-free.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/batched_rollout.py
"""
import numpy as np

import flockbox


def policy(obs, speed=0.6, gain_w=2.0):
    """(B, n, 2) commands: head up the gradient at a fixed speed."""
    g, th = obs["gradients"], obs["headings"]
    err = np.arctan2(g[..., 1], g[..., 0]) - th
    err = np.arctan2(np.sin(err), np.cos(err))
    return np.stack([speed * np.maximum(np.cos(err), 0.0), gain_w * err], axis=-1)


sc = flockbox.load_scenario("assets/scenarios/default.json", steps=1200)
env = flockbox.BatchSimulation(sc, seeds=list(range(1, 9)), threads=2)
obs, info = env.reset()
ret = np.zeros(len(env))
done = np.zeros(len(env), dtype=bool)
while not done.all():
    obs, reward, terminated, truncated, info = env.step(policy(obs), k=10)
    ret += np.where(done, 0.0, reward)
    done |= terminated | truncated
for b, s in enumerate(env.summaries()):
    print(f"seed {env.seeds[b]}: return {ret[b]:8.1f}  leader reached source {s['leader']['reached_source']!s:5}  "
          f"agent-agent contacts {s['contacts']['agent_agent']}")
