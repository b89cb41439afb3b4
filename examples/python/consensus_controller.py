"""Your own controller under the flockbox filter: a rendezvous/consensus law written in Python.

Every agent steers towards the centroid of its neighbours and aligns its heading with theirs. Left
alone the law drives the agents into each other; under `safety.filter: "flockbox"` the same commands
are filtered so that no two bodies touch and no initial edge breaks.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/consensus_controller.py
"""
import numpy as np

import flockbox


def consensus(sim, gain_v=0.8, gain_w=2.0):
    """(n, 2) commands (v m/s, omega rad/s) from the neighbours of the current graph."""
    p, th, n = sim.positions, sim.headings, sim.n
    u = np.zeros((n, 2))
    for i in range(n):
        nbrs = sim.edges[sim.edges[:, 0] == i, 1]
        if len(nbrs) == 0:
            continue
        to_c = p[nbrs].mean(axis=0) - p[i]
        # heading towards the centroid, blended with the neighbours' mean heading (consensus)
        mean_dir = np.arctan2(np.sin(th[nbrs]).mean(), np.cos(th[nbrs]).mean())
        target = np.arctan2(to_c[1] + 0.3 * np.sin(mean_dir), to_c[0] + 0.3 * np.cos(mean_dir))
        err = np.arctan2(np.sin(target - th[i]), np.cos(target - th[i]))
        u[i] = (gain_v * np.linalg.norm(to_c) * max(np.cos(err), 0.0), gain_w * err)
    return u


for filt in ("off", "flockbox"):
    sc = flockbox.load_scenario("assets/scenarios/default.json", steps=1500, overrides={"safety.filter": filt})
    sim = flockbox.Simulation(sc)
    changed = 0
    sim.step()  # one step of the paper's laws to have a graph
    while not sim.done:
        filtered, status = sim.step(controller=consensus)
        changed += int(np.sum(np.abs(filtered[:, 0] - sim.nominal_accel) > 1e-9))
    s = sim.summary()
    print(f"filter {filt:8s}: agent-agent contacts {s['contacts']['agent_agent']:3d}, "
          f"min surface gap {s['contacts']['min_surface_gap']:+.3f} m, "
          f"initial edges broken {s['graph']['initial_edges_broken']}, agent-steps changed by the filter {changed}")
