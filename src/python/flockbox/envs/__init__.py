"""Environments on top of flockbox.Simulation: Gymnasium's Env and VectorEnv and PettingZoo's parallel
API, written to their documented conventions (neither library is needed; where Gymnasium is installed
its Box is used), and checkers that enforce those conventions (docs/python.md, "Environments").

    FlockEnv           the whole flock as one agent: action (n, 2), observation (n, 6)
    FlockVectorEnv     num_envs FlockEnvs, next-step autoreset
    FlockParallelEnv   one agent per robot, local observations, per-agent rewards
    check_env, check_vector_env, check_parallel_env   raise EnvCheckError naming the broken rule
"""
from .checker import RULES, EnvCheckError, check_env, check_parallel_env, check_vector_env
from .flock_env import OBSERVATION_COLUMNS, FlockEnv
from .parallel import NEIGHBOUR_FEATURES, OWN_FEATURES, FlockParallelEnv
from .spaces import GYMNASIUM, Box, StandInBox
from .vector import FlockVectorEnv

__all__ = ["Box", "EnvCheckError", "FlockEnv", "FlockParallelEnv", "FlockVectorEnv", "GYMNASIUM",
           "NEIGHBOUR_FEATURES", "OBSERVATION_COLUMNS", "OWN_FEATURES", "RULES", "StandInBox", "check_env",
           "check_parallel_env", "check_vector_env"]
