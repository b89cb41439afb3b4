"""flockbox.SafetyFilter / flockbox.filter: the simulation's safety stage on arrays (src/python/bind_safety.cpp)."""
import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, SOURCE


@pytest.mark.parametrize("name", ["flockbox", "paper", "off", "dcbf"])
def test_the_array_filter_is_bit_identical_to_the_simulations_filter_stage(name):
    steps = 300 if name == "dcbf" else 150  # dcbf first relaxes a row (slack) after step 233
    sc = flockbox.load_scenario(DEFAULT, steps=steps, overrides={"safety.filter": name})
    sim = flockbox.Simulation(sc, trails=False)
    filt = flockbox.SafetyFilter(sc)  # one per run: the flockbox filter keeps per-agent memory
    assert (filt.name, filt.n) == (name, sc.n)
    changed = 0
    for _ in range(sc.steps):
        sim.step()
        state = sim.sensed_state()  # what the step's filter received ...
        safe, status = filt(state, sim.nominal_commands)  # ... and what the step's laws asked
        assert np.array_equal(safe, sim.filtered_commands)
        assert np.array_equal(status, sim.filter_status)
        assert np.array_equal(filt.active, sim.filter_active)
        assert np.array_equal(filt.slack, sim.filter_slack)
        assert np.array_equal(filt.certificate_holds, sim.certificate_holds)
        changed += int(np.any(filt.active > 0) or np.any(filt.slack > 0))
    if name != "off":
        assert changed > 0  # the comparison covered steps where the filter did something


def test_edges_default_to_the_scenarios_graph_rule():
    sc = flockbox.load_scenario(DEFAULT, steps=20)
    sim = flockbox.Simulation(sc, trails=False)
    sim.step(k=5)
    state = sim.sensed_state()
    a = flockbox.SafetyFilter(sc)
    b = flockbox.SafetyFilter(sc)
    given = a(state, sim.nominal_commands)
    derived = b({k: v for k, v in state.items() if k not in ("edges", "hessians")}, sim.nominal_commands)
    assert np.array_equal(a.edges, b.edges) and np.array_equal(a.edges, state["edges"])
    assert np.array_equal(given[0], derived[0])


def test_filter_on_arrays_from_outside_any_simulation():
    # Two robots of another simulator closing head-on at 1 m/s each (the defaults: unit quadratic field,
    # so mu = distance, d_r = 0.5): left alone at 1.2 m, braked at 0.7 m.
    def state(d):
        return {"positions": np.array([[0.0, 0.0], [d, 0.0]]), "headings": np.array([0.0, np.pi]),
                "speeds": np.array([1.0, 1.0]), "leader": 0}
    nominal = np.array([[1.0, 0.0], [1.0, 0.0]])  # keep going: a_nom = k_a (v_nom - v) = 0
    safe, status = flockbox.filter(state(1.2), nominal)
    assert safe.shape == (2, 2) and status.dtype == np.int32 and np.array_equal(safe, np.zeros((2, 2)))
    safe, status = flockbox.filter(state(0.7), nominal)
    assert np.all(safe[:, 0] < 0)  # both brake
    f = flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT), n=2)
    assert f.n == 2 and f(state(1.2), nominal)[0].shape == (2, 2) and f.calls == 1


def test_bad_inputs_name_the_value_and_the_rule():
    f = flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT))
    n = f.n
    good = {"positions": np.zeros((n, 2)) + np.arange(n)[:, None], "headings": np.zeros(n), "speeds": np.zeros(n)}
    with pytest.raises(KeyError, match="'headings'"):
        f({"positions": good["positions"]}, np.zeros((n, 2)))
    with pytest.raises(ValueError, match=r"state\['speeds'\] has shape \(3,\), need \(8,\)"):
        f({**good, "speeds": np.zeros(3)}, np.zeros((n, 2)))
    with pytest.raises(ValueError, match=r"edges'\]\[0\] = \(0, 0\)"):
        f({**good, "edges": [[0, 0]]}, np.zeros((n, 2)))
    with pytest.raises(ValueError, match="nominal"):
        f(good, np.zeros((n, 3)))
    with pytest.raises(RuntimeError, match="no call yet"):
        flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT)).active
    # safety.obstacles = true used to be refused; the array filter now senses obstacles itself (below).
    assert flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT, overrides={"safety.obstacles": True})).n == n


def test_state_keys_and_dtypes_are_checked_as_in_scenario_files():
    f = flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT))
    n = f.n
    good = {"positions": np.zeros((n, 2)) + np.arange(n)[:, None], "headings": np.zeros(n), "speeds": np.zeros(n)}
    nominal = np.zeros((n, 2))
    # A misspelled key used to be ignored (the scenario field's gradients were used instead).
    with pytest.raises(KeyError, match=r"unknown key 'gradient' \(allowed: positions, headings, speeds, gradients"):
        f({**good, "gradient": np.ones((n, 2))}, nominal)
    # Non-integer edges used to be truncated to agents (0.5, 1.7) -> (0, 1).
    with pytest.raises(TypeError, match=r"state\['edges'\] has dtype float64, need integers"):
        f({**good, "edges": [[0.5, 1.7]]}, nominal)
    with pytest.raises(TypeError, match=r"state\['speeds'\] has dtype bool, need real numbers"):
        f({**good, "speeds": np.ones(n, dtype=bool)}, nominal)
    with pytest.raises(TypeError, match=r"state\['positions'\] has dtype complex128"):
        f({**good, "positions": good["positions"] + 1j}, nominal)
    with pytest.raises(TypeError, match=r"state\['leader'\] = 1.5 \(float\): need an int >= 0"):
        f({**good, "leader": 1.5}, nominal)
    assert f.calls == 0  # nothing above reached the filter
    # Integer dtypes of any width, and int positions, are accepted.
    f({**good, "edges": np.array([[0, 1]], dtype=np.uint8), "positions": good["positions"].astype(int),
       "leader": np.int64(0)}, nominal)
    assert f.calls == 1 and np.array_equal(f.edges, [[0, 1]])


def test_wrong_calls_are_one_line_naming_the_argument():
    # Issue 33 item 9 for the array filter: pybind11's message listed the state dict's arrays.
    f = flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT))
    n = f.n
    good = {"positions": np.zeros((n, 2)) + np.arange(n)[:, None], "headings": np.zeros(n), "speeds": np.zeros(n)}
    u = np.zeros((n, 2))
    cases = [
        (lambda: f(good, u, 3), r"SafetyFilter: positional argument 3 = 3 \(int\) is not taken"),
        (lambda: f(good, nominl=u), r"SafetyFilter: unknown keyword argument 'nominl' \(numpy.ndarray of shape \(8, 2\)"),
        (lambda: f(good), r"SafetyFilter: nominal is missing"),
        (lambda: f(good["positions"], u), r"SafetyFilter: state \(numpy.ndarray of shape \(8, 2\), dtype float64\): need a dict"),
        (lambda: flockbox.filter(good, u, scenario="default"), r"filter: scenario = 'default' \(str\): need a Scenario"),
        (lambda: flockbox.filter(good, u, u), r"filter: positional argument 3 \(numpy.ndarray"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=message) as e:
            call()
        assert "\n" not in str(e.value) and "array(" not in str(e.value), str(e.value)
    assert f.calls == 0
    assert f(state=good, nominal=u)[0].shape == (n, 2)  # keywords still work


@pytest.mark.parametrize("radio", [{"comm.delay_steps": 3, "comm.delay_jitter_steps": 2},
                                   {"comm.loss": 0.3}])
def test_the_array_filter_takes_old_and_lost_messages_bit_identically(radio):
    # Under a delaying or lossy radio sensed_state() carries what each filter received ('messages'); fed
    # back, the array filter runs the one-sided rows on the same data and returns the run's commands.
    sc = flockbox.load_scenario(DEFAULT, steps=150, overrides=radio)
    sim = flockbox.Simulation(sc, trails=False)
    filt = flockbox.SafetyFilter(sc)
    fresh = flockbox.SafetyFilter(sc)  # the same states, every message taken as j's state now
    old = differs = 0
    for _ in range(sc.steps):
        sim.step()
        state = sim.sensed_state()
        safe, status = filt(state, sim.nominal_commands)
        assert np.array_equal(safe, sim.filtered_commands)
        assert np.array_equal(status, sim.filter_status)
        assert np.array_equal(filt.certificate_holds, sim.certificate_holds)
        m = state["messages"]
        assert m["pairs"].shape == (len(m["ages"]), 2) and m["hessians"].shape == (len(m["ages"]), 2, 2)
        old += int(np.count_nonzero(m["ages"] != 0))
        no_msgs = {k: v for k, v in state.items() if k != "messages"}
        differs += int(not np.array_equal(fresh(no_msgs, sim.nominal_commands)[0], safe))
    assert old > 0 and differs > 0  # the messages were old or missing, and that changed the filter's output


def test_messages_are_checked():
    sc = flockbox.load_scenario(DEFAULT, steps=20, overrides={"comm.delay_steps": 2})
    sim = flockbox.Simulation(sc, trails=False)
    sim.step(k=5)
    state = sim.sensed_state()
    f = flockbox.SafetyFilter(sc)
    m = state["messages"]
    with pytest.raises(KeyError, match=r"unknown key 'age' \(allowed: pairs, gradients"):
        f({**state, "messages": {**m, "age": m["ages"]}}, sim.nominal_commands)
    with pytest.raises(ValueError, match=r"\['speeds'\] has shape \(1,\), need \(\d+,\)"):
        f({**state, "messages": {**m, "speeds": np.zeros(1)}}, sim.nominal_commands)
    with pytest.raises(TypeError, match=r"\['ages'\] has dtype float64, need integers"):
        f({**state, "messages": {**m, "ages": m["ages"].astype(float)}}, sim.nominal_commands)
    bad = {k: v.copy() for k, v in m.items()}
    bad["ages"][0] = -2
    with pytest.raises(ValueError, match=r"row 0 .*age -2, need >= 0, or -1"):
        f({**state, "messages": bad}, sim.nominal_commands)
    # A pair that is no edge of the call.
    n = sc.n
    lone = {k: v for k, v in state.items() if k != "messages"}
    lone["edges"] = np.array([[0, 1]])
    with pytest.raises(ValueError, match=r"\(i, j\) = \(2, 3\): j is not a neighbour of i"):
        f({**lone, "messages": {"pairs": [[2, 3]], "gradients": np.zeros((1, 2)), "hessians": np.zeros((1, 2, 2)),
                                "speeds": [0.0], "headings": [0.0], "ages": [1]}}, np.zeros((n, 2)))
    # Old messages with a scenario whose radio is ideal: its filter would take them as fresh.
    ideal = flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT))
    with pytest.raises(ValueError, match=r"age 1 but the scenario's radio is ideal .*one-sided rows"):
        ideal({**lone, "messages": {"pairs": [[0, 1]], "gradients": np.zeros((1, 2)), "hessians": np.zeros((1, 2, 2)),
                                    "speeds": [0.0], "headings": [0.0], "ages": [1]}}, np.zeros((n, 2)))


def test_the_array_filter_senses_obstacles_as_a_run_does():
    # clutter_forest: safety.obstacles on; every call builds a Box2D world with the scenario's trees and the
    # agents' bodies at the given positions and senses them as the simulation does.
    sc = flockbox.load_scenario(str(SOURCE / "assets/scenarios/clutter_forest.json"), steps=200)
    assert len(sc.obstacles) > 0
    sim = flockbox.Simulation(sc, trails=False)
    own = flockbox.SafetyFilter(sc)
    given = flockbox.SafetyFilter(sc, obstacles=sc.obstacles)  # Scenario.obstacles' form ('kind', 'angle')
    bare = flockbox.SafetyFilter(sc, obstacles=[])  # the same filter in an empty world
    differs = 0
    for _ in range(sc.steps):
        sim.step()
        state = sim.sensed_state()
        safe, status = own(state, sim.nominal_commands)
        assert np.array_equal(safe, sim.filtered_commands)
        assert np.array_equal(status, sim.filter_status)
        assert np.array_equal(given(state, sim.nominal_commands)[0], safe)
        differs += int(not np.array_equal(bare(state, sim.nominal_commands)[0], safe))
    assert differs > 0  # the obstacle rows acted on these steps


def test_obstacles_are_checked_as_a_scenarios():
    forest = flockbox.load_scenario(str(SOURCE / "assets/scenarios/clutter_forest.json"))
    with pytest.raises(flockbox.ScenarioError, match=r"obstacles\[0\].*radius"):
        flockbox.SafetyFilter(forest, obstacles=[{"type": "circle", "center": [0, 0], "radius": -1.0}])
    with pytest.raises(flockbox.ScenarioError, match=r"SafetyFilter\(obstacles=...\): unknown key 'world.obstacles\[0\].colour'"):
        flockbox.SafetyFilter(forest, obstacles=[{"type": "circle", "center": [0, 0], "radius": 1.0, "colour": 1}])
    box = flockbox.SafetyFilter(forest, obstacles=[{"type": "box", "center": [1, 2], "half_extents": [0.5, 0.2],
                                                    "angle_deg": 30}])
    assert box.n == forest.n
    with pytest.raises(ValueError, match=r"safety.obstacles = false.*set safety.obstacles true"):
        flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT), obstacles=[{"type": "circle", "center": [0, 0],
                                                                           "radius": 1.0}])
