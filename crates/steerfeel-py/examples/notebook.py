"""The README's Python example, as a script: parameters, a simulation into plot-ready NumPy
columns, and s* of Eq. 5.3 for a batch of ratio sets. Run: python examples/notebook.py"""

import numpy as np

import steerfeel as sf

p = sf.Parameters()  # the embedded default set, params/paper.toml
print(p["eps.motor.damping"], sf.schema()["eps.motor.damping"]["unit"])
p["hwa.motor.damping"] = 1.5 * p["eps.motor.damping"]  # an HWA motor with 50 % more damping

# The EPS under the paper's 4.5 N m, 125 ms pulse; the HWA under a torque table (t, T_em).
eps = sf.simulate("eps", sf.Signal.pulse(4.5, duration=0.125), params=p, t_end=2.0)
table = np.array([[0.0, 0.0], [0.01, 3.3], [0.125, 3.3], [0.135, 0.0]])
hwa = sf.simulate("hwa", table, params=p, t_end=2.0)
print(list(hwa), hwa["t"].shape)
print(f"theta_sw at 2 s: EPS {eps['theta_sw'][-1]:.4f} rad, HWA {hwa['theta_sw'][-1]:.4f} rad")
# import matplotlib.pyplot as plt; plt.plot(eps["t"], eps["theta_sw"], hwa["t"], hwa["theta_sw"])

# s* for a batch: one row per set, one column per ratio of Eq. 5.3 (sf.RATIOS), here c_em'/c_em.
ratios = np.ones((5, len(sf.RATIOS)))
ratios[:, sf.RATIOS.index("c_em")] = [0.5, 0.75, 1.0, 1.5, 2.0]
batch = sf.scaling_coefficients(ratios)  # every core, the GIL released
for c_em, s, err in zip(batch["c_em"], batch["s"], batch["mean_relative_error_pct"]):
    print(f"c_em'/c_em = {c_em:4.2f}: s* = {s:.4f}, error {err:.2f} %")
