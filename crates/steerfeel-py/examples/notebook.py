"""The README's Python example, as a script: parameters as a mapping, simulations into
plot-ready NumPy columns with their units (from rest and from a given state), a Simulator copied
mid-run, a feel figure with its unit, and s* of Eq. 5.3 for a batch of ratio sets. Run: python
examples/notebook.py (tests/test_readme.py checks its output against the README's)."""

import copy

import numpy as np

import steerfeel as sf

p = sf.Parameters()  # the embedded default set, params/paper.toml
print(p["eps.motor.damping"], sf.schema()["eps.motor.damping"]["unit"])
p["hwa.motor.damping"] = 1.5 * p["eps.motor.damping"]  # an HWA motor with 50 % more damping
print(len(p), "keys:", list(p)[:2], "...")  # a mapping: dict(p), p.items(), "eps.rack.mass" in p

# The EPS under the paper's 4.5 N m, 125 ms pulse; the HWA under a torque table (t, T_em).
eps = sf.simulate("eps", sf.Signal.pulse(4.5, duration=0.125), params=p, t_end=2.0)
table = np.array([[0.0, 0.0], [0.01, 3.3], [0.125, 3.3], [0.135, 0.0]])
hwa = sf.simulate("hwa", table, params=p, t_end=2.0)
print(list(hwa), hwa["t"].shape)
print({k: hwa.units[k] for k in ("theta_sw", "omega_sw", "motor_torque", "torsion_bar_torque")})
print(f"theta_sw at 2 s: EPS {eps['theta_sw'][-1]:.4f} rad, HWA {hwa['theta_sw'][-1]:.4f} rad")
# import matplotlib.pyplot as plt; plt.plot(eps["t"], eps["theta_sw"], hwa["t"], hwa["theta_sw"])

# From a state: the steering wheel 0.05 rad ahead of the column, released, on a 10 ms grid.
twist = sf.simulate("hwa", params=p, x0={"theta_sw": 0.05}, t_eval=np.linspace(0.0, 0.05, 6))
print("torsion bar torque [N m]:", np.round(twist["torsion_bar_torque"], 3))

# A Simulator copied mid-run goes on bit for bit as the original (pickle carries it as well).
sim = sf.Simulator("hwa", p)
sim.set_input("T_em", 3.3)
sim.advance(0.1)
snapshot = copy.deepcopy(sim)
sim.advance(0.2)
snapshot.advance(0.2)
print("copy continues bit for bit:", np.array_equal(sim.state, snapshot.state))

# A feel figure of the weave and its SI unit.
weave = sf.feel("weave")
print("torque gradient at 0 g:", round(weave["eps"]["torque_gradient_0g"], 4), weave["units"]["torque_gradient_0g"])

# s* for a batch: one row per set, one column per ratio of Eq. 5.3 (sf.RATIOS), here c_em'/c_em.
ratios = np.ones((5, len(sf.RATIOS)))
ratios[:, sf.RATIOS.index("c_em")] = [0.5, 0.75, 1.0, 1.5, 2.0]
batch = sf.scaling_coefficients(ratios)  # every core, the GIL released; Ctrl-C stops it
for c_em, s, err in zip(batch["c_em"], batch["s"], batch["mean_relative_error_pct"]):
    print(f"c_em'/c_em = {c_em:4.2f}: s* = {s:.4f}, error {err:.2f} %")

# The predicted s* of the set with the damped HWA motor (no simulation), as `scaling predict`.
pred = sf.scaling_predict(p)
print(f"predicted s* = {pred['predicted']:.4f} at c_em'/c_em = {pred['ratios']['c_em']:.2f}")
