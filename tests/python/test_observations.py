"""Observations beyond positions/headings/speeds: the field at any point, source, geometry, pickling, docstrings."""
import pickle

import numpy as np

import flockbox
from conftest import DEFAULT


def test_field_source_geometry_and_kinematics():
    sc = flockbox.load_scenario(DEFAULT, steps=30)
    assert np.array_equal(sc.source_position, [0.0, 0.0]) and sc.radius == 0.1
    assert sc.J(sc.source_position) > sc.J([1.0, 1.0])
    assert np.allclose(sc.grad_J(sc.source_position), 0.0)
    sim = flockbox.Simulation(sc, trails=False)
    assert np.array_equal(sc.grad_J(sim.positions), sim.gradients)  # the same noise-free field
    H = sc.hessian_J(np.zeros((3, 2)))
    assert H.shape == (3, 2, 2) and np.allclose(H, H.transpose(0, 2, 1)) and np.all(np.linalg.eigvalsh(H) < 0)
    sim.step(k=30)
    v = sim.velocities
    assert v.shape == (8, 2) and sim.omegas.shape == (8,)
    along = v[:, 0] * np.cos(sim.headings) + v[:, 1] * np.sin(sim.headings)
    assert np.allclose(along, sim.speeds, atol=0.05)
    assert sc.obstacles == [] and sc.arena is None
    walled = flockbox.load_scenario(DEFAULT, overrides={"world.obstacles": [{"type": "circle", "center": [5, 1], "radius": 0.4}]})
    assert walled.obstacles == [{"kind": "circle", "center": (5.0, 1.0), "radius": 0.4}]


def test_scenario_pickles():
    sc = flockbox.load_scenario(DEFAULT, seed=3, steps=10)
    back = pickle.loads(pickle.dumps(sc))
    assert back.to_dict() == sc.to_dict() and np.array_equal(back.initial_positions, sc.initial_positions)


def test_every_public_member_of_the_stepping_api_has_a_docstring():
    missing = []
    for name in ["Simulation", "BatchSimulation", "Scenario", "SafetyFilter", "filter", "save_png", "load_scenario"]:
        obj = getattr(flockbox, name)
        if not obj.__doc__:
            missing.append(name)
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            for m in dir(obj):
                if not m.startswith("_") and not getattr(getattr(obj, m), "__doc__", None):
                    missing.append(f"{name}.{m}")
    assert missing == []
