"""HDF5 traces (trace_format = "hdf5", trace/trace.h5; docs/outputs.md): read_run and render read them as
their CSV twins, bit for bit, and the h5py + pandas recipe of docs/outputs.md works."""
import re

import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, SOURCE, cli


def same_bits(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture(scope="module")
def twins(tmp_path_factory):
    """The same short run as CSV (flockbox.run) and as HDF5 (the CLI's --trace-format)."""
    base = tmp_path_factory.mktemp("twins")
    s_csv = flockbox.run(DEFAULT, out=base / "csv", steps=80, seed=4, plots=False)
    cli("run", DEFAULT, "--steps", 80, "--seed", 4, "--trace-format", "hdf5", "--out", base / "h5", "--no-plots", "--quiet")
    s_h5 = flockbox.read_run(base / "h5").summary
    return base / "csv", base / "h5", s_csv, s_h5


def test_the_hdf5_run_has_one_file_and_the_same_trace_hash(twins):
    csv_dir, h5_dir, s_csv, s_h5 = twins
    assert sorted(p.name for p in (h5_dir / "trace").iterdir()) == ["trace.h5"]
    assert sorted(p.name for p in (csv_dir / "trace").iterdir()) == ["agents.csv", "edges.csv"]
    assert s_csv["trace_hash"] == s_h5["trace_hash"] != ""


def test_read_run_reads_both_formats_identically(twins):
    csv_dir, h5_dir, _, _ = twins
    a, b = flockbox.read_run(csv_dir), flockbox.read_run(h5_dir)
    assert (a.n, a.recorded_steps) == (b.n, b.recorded_steps) == (8, 17)
    assert list(a.agents) == list(b.agents) and list(a.edges) == list(b.edges)  # same columns, same order
    assert "role" not in b.agents and len(b.agents) == 29 and len(b.edges) == 12
    for k in a.agents:
        assert same_bits(a.agents[k], b.agents[k]), k
    for k in a.edges:
        assert same_bits(a.edges[k], b.edges[k]), k
    assert same_bits(a.positions, b.positions) and same_bits(a.t, b.t)
    assert a.scenario["trace_format"] == "csv" and b.scenario["trace_format"] == "hdf5"


def test_render_from_an_hdf5_folder_gives_the_csv_frames(twins, tmp_path):
    csv_dir, h5_dir, _, _ = twins
    for d in (csv_dir, h5_dir):
        cli("render", d, "--size", "320x240", "--every", 40)
    for name in ("final.png", "frames/frame_000001.png", "frames/frame_000002.png"):
        assert np.array_equal(flockbox.read_png(csv_dir / name), flockbox.read_png(h5_dir / name)), name
    assert np.array_equal(flockbox.render(h5_dir, size=(200, 160), step=40), flockbox.render(csv_dir, size=(200, 160), step=40))


def test_a_simulation_writes_the_scenarios_format(tmp_path):
    sc = flockbox.load_scenario(DEFAULT, seed=4, steps=80, overrides={"trace_format": "hdf5"})
    sim = flockbox.Simulation(sc, trace_dir=tmp_path / "sim")
    while not sim.done:
        sim.step(k=7 if sim.scenario.steps - sim.step_index >= 7 else 1)
    h = sim.finish_trace()
    assert sorted(p.name for p in (tmp_path / "sim" / "trace").iterdir()) == ["trace.h5"]
    ref = flockbox.run(DEFAULT, out=tmp_path / "ref", steps=80, seed=4, plots=False)
    assert h == ref["trace_hash"]
    a, b = flockbox.read_run(tmp_path / "ref"), flockbox.read_run(tmp_path / "sim")
    assert all(same_bits(a.agents[k], b.agents[k]) for k in a.agents)


def test_a_bad_trace_format_is_refused():
    with pytest.raises(flockbox.ScenarioError, match="trace_format"):
        flockbox.load_scenario(DEFAULT, overrides={"trace_format": "parquet"})
    assert cli("run", DEFAULT, "--trace-format", "parquet", check=False).returncode != 0


def test_the_h5py_and_pandas_recipe_of_docs_outputs(twins):
    """Runs the docs/outputs.md code block (python) that reads trace.h5 with h5py and pandas."""
    h5py = pytest.importorskip("h5py")  # Debian's python3-h5py (scripts/bootstrap.sh)
    pd = pytest.importorskip("pandas")  # python3-pandas
    csv_dir, h5_dir, _, _ = twins
    doc = (SOURCE / "docs" / "outputs.md").read_text()
    block = re.search(r"<!-- hdf5-recipe -->\s*```python\n(.*?)```", doc, re.S).group(1)
    ns = {}
    exec(compile(block.replace("renders/default", str(h5_dir)), "docs/outputs.md", "exec"), ns)
    agents, edges = ns["agents"], ns["edges"]
    assert isinstance(agents, pd.DataFrame) and isinstance(edges, pd.DataFrame)
    with open(csv_dir / "trace" / "agents.csv") as f:
        header = f.readline().strip().split(",")
    assert list(agents.columns) == header
    a = flockbox.read_run(csv_dir)
    assert same_bits(agents["x"].to_numpy().reshape(a.recorded_steps, a.n), a.agents["x"])
    assert set(agents["role"]) == {"leader", "follower"}
    assert len(ns["leader"]) == a.recorded_steps
    assert same_bits(edges["h_ij"].to_numpy(), a.edges["h_ij"])
    with h5py.File(h5_dir / "trace" / "trace.h5", "r") as f:
        d = f["agents"]
        assert d.chunks is not None and d.compression == "gzip" and d.shuffle
