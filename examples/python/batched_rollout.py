"""A batched rollout with the Gymnasium-style API: 8 seeds stepped together in C++ on 2 threads.

The policy is written here in NumPy, not the paper's flocking laws: the leader climbs the gradient and
the others follow it. The scenario's flockbox filter keeps every member collision-free; in some seeds
it also holds the flock still (a band conflict, reported as a deadlock: docs/safety.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/batched_rollout.py
"""
import numpy as np

import flockbox


def policy(obs, leader=0, speed=0.5, gap=1.0, gain_w=2.0):
    """(B, n, 2) commands (v m/s, omega rad/s): the leader heads up the gradient, the others head for
    the leader and slow down within `gap` metres of it."""
    p, g, th = obs["positions"], obs["gradients"], obs["headings"]
    to_leader = p[:, leader:leader + 1, :] - p                   # (B, n, 2)
    dist = np.linalg.norm(to_leader, axis=-1)                   # (B, n)
    target = np.arctan2(to_leader[..., 1], to_leader[..., 0])
    target[:, leader] = np.arctan2(g[:, leader, 1], g[:, leader, 0])
    err = np.arctan2(np.sin(target - th), np.cos(target - th))
    v = speed * np.clip(dist - gap, 0.0, 1.0)
    v[:, leader] = speed
    return np.stack([v * np.maximum(np.cos(err), 0.0), gain_w * err], axis=-1)


sc = flockbox.load_scenario("assets/scenarios/default.json", steps=2000)
env = flockbox.BatchSimulation(sc, seeds=list(range(1, 9)), threads=2)
obs, info = env.reset(seed=1)  # members get seeds 1..8 (Gymnasium's vector rule)
ret = np.zeros(len(env))
done = np.zeros(len(env), dtype=bool)
while not done.all():
    obs, reward, terminated, truncated, info = env.step(policy(obs), k=10)
    ret += np.where(done, 0.0, reward)
    done |= terminated | truncated
for b, s in enumerate(env.summaries()):
    print(f"seed {env.seeds[b]}: return {ret[b]:8.1f}  leader reached source {s['leader']['reached_source']!s:5}  "
          f"agent-agent contacts {s['contacts']['agent_agent']}  deadlock {s['mission']['deadlock']}")
