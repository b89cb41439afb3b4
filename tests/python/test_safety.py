"""flockbox.SafetyFilter / flockbox.filter: the simulation's safety stage on arrays (src/python/bind_safety.cpp)."""
import numpy as np
import pytest

import flockbox
from conftest import DEFAULT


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
    with pytest.raises(ValueError, match="safety.obstacles"):
        flockbox.SafetyFilter(flockbox.load_scenario(DEFAULT, overrides={"safety.obstacles": True}))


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
