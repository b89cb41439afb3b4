"""flockbox.Simulation (src/python/bind_simulation.cpp, sim_handle.cpp) and the nominal-override hook
in Simulation::step (src/sim/simulation.cpp)."""
import json
import math
import threading

import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, cli, without_timing


def small(**kw):
    return flockbox.load_scenario(DEFAULT, steps=kw.pop("steps", 120), **kw)


def test_arrays_have_the_stated_shapes_and_dtypes():
    sim = flockbox.Simulation(small())
    n = sim.n
    # Before the first step: the initial state.
    assert np.array_equal(sim.positions.astype(np.float32), sim.scenario.initial_positions.astype(np.float32))
    assert sim.step_index == 0 and sim.t == 0.0
    filtered, status = sim.step(k=3)
    assert sim.step_index == 3 and sim.t == pytest.approx(0.03)
    expect = {
        "positions": ((n, 2), np.float64), "headings": ((n,), np.float64), "speeds": ((n,), np.float64),
        "gradients": ((n, 2), np.float64), "nominal_commands": ((n, 2), np.float64),
        "nominal_accel": ((n,), np.float64), "filtered_commands": ((n, 2), np.float64),
        "filter_status": ((n,), np.int32), "filter_active": ((n,), np.int32),
    }
    for name, (shape, dtype) in expect.items():
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == dtype, name
        assert np.all(np.isfinite(a)), name
    assert filtered.shape == (n, 2) and status.dtype == np.int32
    assert np.array_equal(filtered, sim.filtered_commands) and np.array_equal(status, sim.filter_status)
    E = sim.edges.shape[0]
    assert E > 0 and E % 2 == 0  # both directions
    assert sim.edges.shape == (E, 2) and sim.edges.dtype == np.int32
    assert sim.mu.shape == (E,) and sim.h.shape == (E,) and sim.mu.dtype == np.float64
    # μ_ij = |∇J_j − ∇J_i| in gradient space; the edge list is symmetric.
    pairs = {tuple(e) for e in sim.edges}
    assert all((j, i) in pairs for i, j in pairs)
    # Quadratic field: gradients are exactly -2 H (p - c); heading in (-pi, pi].
    assert np.all(np.abs(sim.headings) <= math.pi)


def test_python_stepping_gives_the_clis_trace_hash(tmp_path):
    cli_dir = tmp_path / "cli"
    cli("run", DEFAULT, "--seed", 3, "--steps", 200, "--out", cli_dir, "--no-plots", "--quiet")
    cli_summary = json.loads((cli_dir / "summary.json").read_text())

    sim = flockbox.Simulation(flockbox.load_scenario(DEFAULT, seed=3, steps=200), trace_dir=tmp_path / "py")
    ks = [1, 7, 1, 30]
    while not sim.done:  # uneven chunks: the trace must not depend on how Python splits the run
        sim.step(k=min(ks[sim.step_index % len(ks)], sim.scenario.steps - sim.step_index))
    h = sim.finish_trace()
    assert h == cli_summary["trace_hash"]
    for f in ("agents.csv", "edges.csv"):
        assert (tmp_path / "py" / "trace" / f).read_bytes() == (cli_dir / "trace" / f).read_bytes()
    # summary() is summary.json, up to the timing fields; the folder is a run folder.
    assert without_timing(sim.summary()) == without_timing(cli_summary)
    py_summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert without_timing(py_summary) == without_timing(cli_summary)
    assert (tmp_path / "py" / "scenario.resolved.json").read_bytes() == (cli_dir / "scenario.resolved.json").read_bytes()
    assert flockbox.read_run(tmp_path / "py").recorded_steps == flockbox.read_run(cli_dir).recorded_steps


def test_a_controller_returning_the_laws_commands_changes_nothing(tmp_path):
    a = flockbox.Simulation(small(), trace_dir=tmp_path / "a")
    b = flockbox.Simulation(small(), trace_dir=tmp_path / "b")
    a.step(k=120)
    b.step(k=120, controller=lambda s: s.nominal_commands)  # inside the step: this step's laws
    assert a.finish_trace() == b.finish_trace()


def test_nominal_array_replaces_the_laws_for_that_step():
    sim = flockbox.Simulation(small(overrides={"safety.filter": "off"}))
    nominal = np.zeros((sim.n, 2))
    nominal[:, 0] = 0.2  # everyone straight ahead at 0.2 m/s
    nominal[0, 1] = 0.5
    sim.step(nominal=nominal)
    assert np.array_equal(sim.nominal_commands, nominal)
    # Filter off: the command goes through as is (a = k_a (v_nom - v), omega unchanged).
    assert np.array_equal(sim.filtered_commands[:, 1], nominal[:, 1])
    assert np.all(sim.filter_active == 0)
    sim.step(k=5, nominal=nominal)
    assert np.allclose(sim.speeds, 0.2, atol=1e-6)
    sim.step()  # and back to the paper's laws
    assert not np.array_equal(sim.nominal_commands, nominal)


def test_bad_nominal_arrays_are_rejected():
    sim = flockbox.Simulation(small())
    with pytest.raises(ValueError, match=r"shape \(3, 2\), need \(8, 2\)"):
        sim.step(nominal=np.zeros((3, 2)))
    bad = np.zeros((8, 2))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        sim.step(nominal=bad)
    with pytest.raises(ValueError, match="controller"):
        sim.step(controller=lambda s: np.zeros(8))
    with pytest.raises(ZeroDivisionError):
        sim.step(controller=lambda s: 1 / 0)
    assert sim.step_index == 0  # nothing was stepped
    sim.step()
    assert sim.step_index == 1


def charge_scenario(filter_name):
    """Agents 1 and 2 start 1.5 m from agent 0 and will be driven straight at it."""
    return flockbox.load_scenario({
        "name": "charge", "seed": 1, "dt": 0.01, "steps": 400,
        "field": {"type": "quadratic", "eigenvalues": [1.0, 1.0], "center": [20, 20]},
        "agents": {"count": 3, "leader": 0, "radius": 0.1,
                   "initial": [[0, 0, 0], [1.5, 0, math.pi], [0, 1.5, -math.pi / 2]]},
        "followers": {"law": "orientation_based", "d_star": 1.0, "k_fv": 0.1, "k_fomega": 0.2},
        "graph": {"type": "dynamic", "r": 10.0},
        "safety": {"filter": filter_name, "d_r": 0.5, "a_min": -2.0, "a_max": 2.0,
                   "omega_min": -3.0, "omega_max": 3.0},
        "actuation": {"mode": "velocity", "k_a": 5.0},
    })


def charge_at_agent_0(sim):
    p, th = sim.positions, sim.headings
    u = np.zeros((sim.n, 2))
    for i in (1, 2):
        d = p[0] - p[i]
        err = math.atan2(d[1], d[0]) - th[i]
        u[i] = (1.5, 4.0 * math.atan2(math.sin(err), math.cos(err)))
    return u


@pytest.mark.parametrize("mode", ["controller", "nominal"])
def test_the_flockbox_filter_keeps_a_charging_controller_collision_free(mode):
    results = {}
    for f in ("off", "flockbox"):
        sim = flockbox.Simulation(charge_scenario(f))
        changed = 0
        while not sim.done:
            if mode == "controller":
                sim.step(controller=charge_at_agent_0)
            else:
                sim.step(nominal=charge_at_agent_0(sim))
            changed += int(np.any(np.abs(sim.filtered_commands[:, 0] - sim.nominal_accel) > 1e-9))
        results[f] = (sim.contacts(), sim.summary(), changed)
    off, fb = results["off"], results["flockbox"]
    assert off[0]["agent_agent"] > 0  # the controller does hit agent 0 when nothing filters it
    assert fb[0]["agent_agent"] == 0 and fb[0]["min_surface_gap"] > 0
    assert fb[1]["contacts"]["agent_agent"] == 0 and fb[1]["graph"]["initial_edges_broken"] == 0
    assert fb[2] > 0  # and the returned filtered commands show the filter braking


def test_step_releases_the_gil():
    sim = flockbox.Simulation(flockbox.load_scenario(flockbox.bench_scene(400, "flockbox", 400)), trails=False)
    seen, stop = [], threading.Event()

    def watch():  # reads step_index while the main thread is inside one step(k=...) call
        while not stop.is_set():
            v = sim.step_index
            if not seen or seen[-1] != v:
                seen.append(v)

    t = threading.Thread(target=watch)
    t.start()
    try:
        sim.step(k=300)
    finally:
        stop.set()
        t.join()
    # With the GIL held for the whole call, the watcher could only ever see 0 or 300.
    assert any(0 < v < 300 for v in seen), sorted(set(seen))[:10]


def test_render_is_the_clis_frame(tmp_path):
    out = tmp_path / "cli"
    cli("run", DEFAULT, "--steps", 60, "--frames", "--every", 25, "--size", "320x240", "--out", out,
        "--no-plots", "--quiet")
    sim = flockbox.Simulation(flockbox.load_scenario(DEFAULT, steps=60))
    sim.step(k=51)  # frame_000002 is step 50
    img = flockbox.render(sim, size=(320, 240))
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    ref = flockbox.read_png(out / "frames" / "frame_000002.png")
    assert ref.shape == (240, 320, 4)
    assert np.array_equal(img, ref[:, :, :3])
    flockbox.save_png(img, tmp_path / "me.png")
    assert np.array_equal(flockbox.read_png(tmp_path / "me.png")[:, :, :3], img)
    # t = 0 (issue 33 item 5): the initial state, as the scenario placed the bodies.
    fresh = flockbox.Simulation(small())
    first = flockbox.render(fresh, size=(320, 240))
    assert first.shape == (240, 320, 3) and np.array_equal(first, flockbox.render(fresh, size=(320, 240)))
    other = flockbox.render(flockbox.Simulation(small(seed=6)), size=(320, 240))
    assert not np.array_equal(first, other)  # another seed, other starts: the frame shows them
    fresh.step()
    assert not np.array_equal(first, flockbox.render(fresh, size=(320, 240)))


def test_a_traced_simulation_follows_the_clis_folder_rule(tmp_path):
    # Issue 33 defect 1 / issue 34: a finished run survives until the new trace is finished, then is replaced
    # whole (no mix of seeds); a folder holding a user's file, or a non-empty folder that is no run, is refused.
    out = tmp_path / "A"
    flockbox.run(DEFAULT, out=out, seed=4, steps=40, plots=False)
    before = (out / "summary.json").read_bytes()
    sim = flockbox.Simulation(flockbox.load_scenario(DEFAULT, seed=9, steps=60), trace_dir=out)
    sim.step(k=20)
    assert (out / "summary.json").read_bytes() == before, "the old run stays whole while the new one is traced"
    assert json.loads((out / "scenario.resolved.json").read_text())["seed"] == 4
    h = sim.finish_trace()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trace_hash"] == h and summary["seed"] == 9 and summary["steps"] == 20
    assert json.loads((out / "scenario.resolved.json").read_text())["seed"] == 9
    assert flockbox.read_run(out).recorded_steps > 0
    assert (out / "trace" / "agents.csv").read_text().splitlines()[-1].startswith("19,"), "the last row is step 19 (the 20th)"
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="holds 'notes.txt', which flockbox did not write"):
        flockbox.Simulation(small(), trace_dir=out)
    assert (out / "notes.txt").read_text() == "mine"
    user = tmp_path / "user"
    user.mkdir()
    (user / "thesis.tex").write_text("mine")
    with pytest.raises(ValueError, match="holds no flockbox run"):
        flockbox.Simulation(small(), trace_dir=user)
    assert sorted(p.name for p in user.iterdir()) == ["thesis.tex"]


def test_a_trace_finishes_at_the_horizon_and_when_the_simulation_is_dropped(tmp_path):
    # Issue 33 defect 2: no finish_trace() call is needed for a complete run folder.
    sim = flockbox.Simulation(small(steps=50), trace_dir=tmp_path / "horizon")
    sim.step(k=50)
    summary = json.loads((tmp_path / "horizon" / "summary.json").read_text())
    assert summary["steps"] == 50 and len(summary["trace_hash"]) == 16
    assert sim.finish_trace() == summary["trace_hash"], "finishing again returns the same hash"
    dropped = flockbox.Simulation(small(steps=50), trace_dir=tmp_path / "dropped")
    dropped.step(k=30)
    del dropped
    import gc
    gc.collect()
    summary = json.loads((tmp_path / "dropped" / "summary.json").read_text())
    assert summary["steps"] == 30
    assert (tmp_path / "dropped" / "trace" / "agents.csv").read_text().splitlines()[-1].startswith("29,")


def test_type_errors_are_one_line_naming_the_argument_and_the_type():
    # Issue 33 item 9: pybind11's own message listed every argument's repr (whole arrays).
    sim = flockbox.Simulation(small(), trails=False)
    u = np.zeros((sim.n, 2))
    cases = [
        (lambda: sim.step(1, u), r"step: positional argument 2 \(numpy.ndarray of shape \(8, 2\), dtype float64\) is not taken"),
        (lambda: sim.step(k=1.5), r"step: k = 1.5 \(float\): need an int >= 0"),
        (lambda: sim.step(k="3"), r"step: k = '3' \(str\): need an int >= 0"),
        (lambda: sim.step(nominl=u), r"step: unknown keyword argument 'nominl' \(numpy.ndarray of shape \(8, 2\), dtype float64\) \(allowed: k, nominal, controller\)"),
        (lambda: sim.step(nominal="fast"), r"nominal: a str is not convertible to a float64 array"),
        (lambda: sim.step(controller=u), r"step: controller \(numpy.ndarray of shape \(8, 2\), dtype float64\): need a callable"),
        (lambda: sim.reset(1, 2), r"reset: positional argument 2 = 2 \(int\) is not taken"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=message) as e:
            call()
        assert "\n" not in str(e.value) and "array(" not in str(e.value), str(e.value)
    assert sim.step_index == 0  # nothing above stepped
    assert sim.step(k=np.int64(2))[0].shape == (sim.n, 2) and sim.step_index == 2  # numpy ints are ints
    with pytest.raises(ValueError, match="step: k = -1, need >= 0"):
        sim.step(k=-1)


def test_the_certificates_verdict_and_slack_are_exposed_per_step():
    # Issue 33 item 7: dcbf's status says "optimal" while its soft rows let bodies touch (Fig. 6 set-up).
    sc = flockbox.load_scenario("paper/fig6_collision_free_cbf", overrides={"safety.filter": "dcbf"})
    sim = flockbox.Simulation(sc, trails=False)
    while sim.contacts()["agent_agent"] == 0:
        sim.step()
        assert sim.step_index < sc.steps, "the set-up no longer makes dcbf bodies touch"
    assert np.all(sim.filter_status == 0)  # "optimal" ...
    assert not sim.certificate_holds.all() and sim.filter_slack.max() > 0  # ... with its rows violated
    assert sim.certificate_holds.dtype == np.bool_ and sim.filter_slack.shape == (sim.n,)
    assert np.array_equal(sim.certificate_holds, sim.filter_slack == 0)  # here the slack is what breaks it
    assert sim.max_slack >= sim.filter_slack.max() > 0
    # The flockbox filter's certificate holds at every step of the default run, with no slack; "off" has none.
    fb = flockbox.Simulation(small(steps=200), trails=False)
    off = flockbox.Simulation(small(steps=200, overrides={"safety.filter": "off"}), trails=False)
    for _ in range(200):
        fb.step()
        off.step()
        assert fb.certificate_holds.all() and not off.certificate_holds.any()
    assert fb.max_slack == 0.0 and off.max_slack == 0.0


def test_mu_is_the_measured_value_and_mu_true_and_message_ages_say_what_was_true_and_received():
    # Issue 33 item 8. Exact sensing, ideal radio: the two are the same numbers.
    exact = flockbox.Simulation(small(), trails=False)
    exact.step(k=5)
    assert np.array_equal(exact.mu, exact.mu_true) and not exact.message_ages.any()
    assert exact.mu_true.shape == exact.mu.shape == (exact.edges.shape[0],)
    # Noisy readings: mu is measured (off by up to a few noise sigmas), mu_true is the field's.
    noisy = flockbox.Simulation(small(overrides={"sensing.noise_std": 0.05}), trails=False)
    noisy.step(k=5)
    g = noisy.scenario.grad_J(noisy.sensed_state()["positions"])  # noise-free, where the agents sensed
    e = noisy.edges
    assert np.allclose(noisy.mu_true, np.linalg.norm(g[e[:, 1]] - g[e[:, 0]], axis=1), rtol=0, atol=1e-12)
    err = np.abs(noisy.mu - noisy.mu_true)
    assert err.max() > 0 and err.max() < 0.5
    # Delay and loss: the age of what each agent used, per edge.
    late = flockbox.Simulation(small(overrides={"comm.delay_steps": 3, "comm.loss": 0.3}), trails=False)
    late.step(k=40)
    ages = late.message_ages
    assert ages.dtype == np.int32 and ages.shape == (late.edges.shape[0],)
    assert ages.min() >= 3 or (ages.min() == -1 and (ages[ages >= 0] >= 3).all())
    assert ages.max() > 3  # a lost message leaves an older one in use
    assert not np.array_equal(late.mu, late.mu_true)


def test_a_restored_snapshot_continues_bit_identically(tmp_path):
    # snapshot() records the scenario, the step index and every input; restore() rebuilds and replays.
    sc = small(steps=120, overrides={"sensing.noise_std": 0.02})  # noise: the replay must redraw it identically
    u = np.tile([0.3, 0.1], (sc.n, 1))

    def law(s):
        return s.nominal_commands * np.array([0.8, 1.0]) + 0.01 * s.step_index

    a = flockbox.Simulation(sc, trace_dir=tmp_path / "a")
    a.step(k=20)
    a.step(k=10, nominal=u)
    a.step(k=15, controller=law)
    snap = a.snapshot()
    assert snap.step_index == 45 and snap.input_runs == 17  # laws, u, then 15 controller steps
    b = flockbox.Simulation(sc.with_seed(9), trace_dir=tmp_path / "b")
    b.step(k=7)  # another episode first: restore replaces it
    b.restore(snap)
    c = a.copy()
    assert b.step_index == c.step_index == 45 and b.scenario.seed == sc.seed
    for sim in (a, b, c):
        assert np.array_equal(sim.positions, a.positions) and np.array_equal(sim.filtered_commands, a.filtered_commands)
    at45 = a.positions
    d = flockbox.Simulation(sc)
    d.step(k=45)
    assert not np.array_equal(d.positions, at45)  # the inputs mattered: a replay without them would differ
    for sim in (a, b, c):
        sim.step(k=25, controller=law)
        sim.step(k=50)
    assert a.done and b.done and c.done
    for sim in (b, c):
        assert np.array_equal(sim.positions, a.positions) and np.array_equal(sim.mu, a.mu)
    assert a.finish_trace() == b.finish_trace()
    for name in ("agents.csv", "edges.csv"):
        assert (tmp_path / "a" / "trace" / name).read_bytes() == (tmp_path / "b" / "trace" / name).read_bytes()
    with pytest.raises(RuntimeError, match="snapshot: this Simulation is inside step"):
        flockbox.Simulation(sc).step(controller=lambda s: s.snapshot())
    with pytest.raises(RuntimeError, match="record_inputs=False"):
        flockbox.Simulation(sc, record_inputs=False).copy()


def test_time_to_source_is_the_summarys_and_none_until_the_leader_arrives():
    # The binding flockbox.envs terminates on (issue 33): the C++ verdict, not a second test in Python.
    sim = flockbox.Simulation(small(steps=1500), trails=False)
    assert sim.time_to_source is None
    sim.step(k=580)
    assert sim.time_to_source is None and not sim.summary()["leader"]["reached_source"]
    sim.step(k=20)
    arrived = sim.time_to_source
    assert arrived == sim.summary()["leader"]["time_to_source"] and 5.8 <= arrived < 6.0
    sim.step(k=100)
    assert sim.time_to_source == arrived  # the first arrival, kept
    sim.reset(seed=5)
    assert sim.time_to_source is None
