"""The flockbox filter on another simulator's robots (docs/python.md, "The safety filter on its own"):
three robots in a column drive at 1 m/s toward a wall-like box; their messages reach each other 2 steps
late. The filter brakes them before the box and keeps their band. Prints a line per 100 steps; run by
tests/python/test_examples.py."""
import numpy as np

import flockbox

# The scenario carries the filter's parameters: a delaying radio (so the filter uses its one-sided rows)
# and obstacle rows on; the obstacle itself is given to the filter.
sc = flockbox.load_scenario("default", overrides={"agents.count": 3, "comm.delay_steps": 2,
                                                  "safety.obstacles": True})
FACE = 6.0  # the box's face toward the robots (x, m)
box = [{"type": "box", "center": [FACE + 0.3, 5.0], "half_extents": [0.3, 3.0], "angle_deg": 0.0}]
filt = flockbox.SafetyFilter(sc, obstacles=box)

n, delay = 3, 2
d_r = sc.to_dict()["safety"]["d_r"]
# A column along y spaced so that neighbours are at twice d_r in gradient space (inside the band).
unit = np.linalg.norm(sc.grad_J(np.array([3.0, 5.5])) - sc.grad_J(np.array([3.0, 5.0]))) / 0.5
p = np.column_stack([np.full(n, 3.0), 5.0 + (np.arange(n) - 1) * 2.0 * d_r / unit])
theta, v = np.zeros(n), np.zeros(n)
pairs = np.array([(i, j) for i in range(n) for j in range(n) if i != j])
sent = []  # what each robot broadcast each step: (gradients, hessians, speeds, headings)
for step in range(400):
    g, H = sc.grad_J(p), sc.hessian_J(p)
    sent.append((g, H, v.copy(), theta.copy()))
    og, oH, ov, oth = sent[max(0, step - delay)]
    j = pairs[:, 1]
    messages = {"pairs": pairs, "gradients": og[j], "hessians": oH[j], "speeds": ov[j], "headings": oth[j],
                "ages": np.full(len(pairs), min(step, delay))}
    state = {"positions": p, "headings": theta, "speeds": v, "gradients": g, "hessians": H,
             "edges": np.array([[0, 1], [1, 2], [0, 2]]), "messages": messages}
    safe, status = filt(state, np.column_stack([np.ones(n), np.zeros(n)]))
    # The other simulator's own integrator: a unicycle, semi-implicit Euler.
    v = v + safe[:, 0] * sc.dt
    theta = theta + safe[:, 1] * sc.dt
    p = p + (v * sc.dt)[:, None] * np.column_stack([np.cos(theta), np.sin(theta)])
    if step % 100 == 99:
        mu = [np.linalg.norm(sc.grad_J(p[a]) - sc.grad_J(p[b])) for a, b in [(0, 1), (1, 2), (0, 2)]]
        print(f"step {step + 1} x {np.round(p[:, 0], 3).tolist()} speeds {np.round(v, 3).tolist()} "
              f"min mu {min(mu):.3f} status {status.tolist()}")
gap = FACE - (p[:, 0] + sc.radius)
print(f"final min gap to box {gap.min():.3f} m, d_r {d_r}")
