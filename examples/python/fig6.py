"""The paper's Fig. 6 set-up under both safety filters, stepped from Python (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/fig6.py [OUT_DIR]
"""
import pathlib
import sys

import flockbox

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "renders/python/fig6")
out.mkdir(parents=True, exist_ok=True)
for filt in ("paper", "flockbox"):
    sc = flockbox.load_scenario("assets/scenarios/paper/fig6_collision_free_cbf.json",
                                overrides={"safety.filter": filt})
    sim = flockbox.Simulation(sc)
    while not sim.done:
        sim.step(k=100)
    s = sim.summary()
    print(f"{filt:8s} min mu {s['graph']['min_mu']:.3f} (d_r 0.5)  contacts {s['contacts']['agent_agent']}  "
          f"initial edges broken {s['graph']['initial_edges_broken']}  "
          f"leader at source {s['leader']['reached_source']}")
    flockbox.save_png(flockbox.render(sim, size=(600, 600)), out / f"fig6_{filt}.png")
