"""The Gymnasium- and PettingZoo-style environments (docs/python.md, "Environments"): each checked by its
checker, then a seeded episode of each with a hand-written policy (steer every robot toward the source).
Prints one line per environment; tests/python/test_examples.py runs it."""
import numpy as np

from flockbox.envs import (FlockEnv, FlockParallelEnv, FlockVectorEnv, check_env, check_parallel_env,
                           check_vector_env)


def toward_source(obs, source, max_speed):
    """(n, 6) observation -> (n, 2) action: speed max_speed/2, turn toward the source."""
    bearing = np.arctan2(source[1] - obs[:, 1], source[0] - obs[:, 0])
    turn = np.angle(np.exp(1j * (bearing - obs[:, 2])))
    return np.column_stack([np.full(len(obs), 0.5 * max_speed), np.clip(2.0 * turn, -1.0, 1.0)])


opts = {"steps": 300, "overrides": {"agents.count": 6}}
env = FlockEnv("default", seed=3, **opts)
check_env(env)
obs, info = env.reset(seed=3)
src = env.scenario.source_position
total, changed, steps = 0.0, 0.0, 0
while True:
    obs, reward, terminated, truncated, info = env.step(toward_source(obs, src, 1.0))
    total += reward
    changed = max(changed, info["filter_change_max"])
    steps += 1
    if terminated or truncated:
        break
print(f"FlockEnv steps {steps} return {total:.1f} final distance {info['leader_distance']:.2f} "
      f"max filter change {changed:.2f} contacts {info['agent_agent_contacts']} "
      f"certificate held {info['certificate_held']}")
env.close()

venv = FlockVectorEnv("default", num_envs=2, **opts)
check_vector_env(venv)
obs, info = venv.reset(seed=10)
for _ in range(50):
    acts = np.stack([toward_source(o, src, 1.0) for o in obs])
    obs, rewards, term, trunc, info = venv.step(acts)
print(f"FlockVectorEnv members {venv.num_envs} rewards {np.round(rewards, 2).tolist()} seeds {info['seed'].tolist()}")
venv.close()

penv = FlockParallelEnv("default", seed=3, **opts)
check_parallel_env(penv)
observations, infos = penv.reset(seed=3)
for _ in range(50):
    actions = {a: np.array([0.5, 0.0]) for a in penv.agents}
    observations, rewards, terms, truncs, infos = penv.step(actions)
print(f"FlockParallelEnv agents {len(penv.agents)} mean reward {np.mean(list(rewards.values())):.2f} "
      f"neighbours seen by agent_0 {infos['agent_0']['neighbors']}")
penv.close()
