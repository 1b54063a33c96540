#!/usr/bin/env python3
"""Peer benchmark: steerfeel's column EPS model in SciPy solve_ivp (LSODA, Radau).

The model is the one crates/steerfeel/src/models.rs and worm.rs implement: Eqs. 3.1 to 3.5 with
the worm contact of Eqs. 3.16 to 3.28 (total-displacement dh, sliding velocity along the
thread), with the parameters read from params/paper.toml (the embedded default set), under the
paper's reference pulse T_em = 4.5 N m for 0 <= t < 0.125 s, from rest, for 5 s. Like steerfeel,
the run is cut at the pulse end (two solve_ivp calls), so no solver steps across the edge.

Prints, per method, the wall time of the whole 5 s run (best of --repeat), the step counts and
the final steering wheel angle theta_sw(5 s), and its relative deviation from steerfeel's RK4 at
dt = 1e-6 s (`--reference`; `cargo run --release -p steerfeel --example solver_stats [-- FILE]`
prints it for any parameter file: 45.781216375046 rad for params/paper.toml, 35.545613100559 rad
for params/literature.toml).

    pip install -r bench/requirements.txt
    python3 bench/peer_scipy.py                    # LSODA and Radau at rtol 1e-6, atol 1e-8
    python3 bench/peer_scipy.py --rtol 1e-9 --atol 1e-11 --methods LSODA
    python3 bench/peer_scipy.py --params params/literature.toml --reference 35.545613100559
"""

import argparse
import math
import pathlib
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

# steerfeel RK4, dt = 1e-6 s, theta_sw(5 s) [rad] on params/paper.toml (the default --params)
RK4_1E6_FINAL_ANGLE = 45.781216375046


def load_params(path):
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    return doc["eps"], doc["excitation"]


def make_rhs(eps, excitation, amplitude):
    sw, tb, col, worm, mot, wd, rack = (
        eps["steering_wheel"], eps["torsion_bar"], eps["column"], eps["worm"], eps["motor"],
        eps["worm_drive"], eps["rack"],
    )
    j_sw, c_sw = sw["inertia"], sw["damping"]
    k_tb = tb["stiffness"]
    j_ww, c_ww = col["inertia"], col["damping"]
    j_wg = worm["inertia"]
    j_em, c_em, k_ms, c_ms = mot["inertia"], mot["damping"], mot["shaft_stiffness"], mot["shaft_damping"]
    r_wg, r_ww = wd["worm_radius"], wd["wheel_radius"]
    gamma, beta = math.radians(wd["lead_angle_deg"]), math.radians(wd["pressure_angle_deg"])
    sg, cg, cb = math.sin(gamma), math.cos(gamma), math.cos(beta)
    k_c = wd["contact_stiffness"]
    h0 = wd["preload"] / (2.0 * k_c * math.sin(beta))  # Eq. 3.16
    mu_max, sharp = wd["friction_max"], wd["friction_sharpness"]
    m_r, k_r, c_r, r_p, c_f = rack["mass"], rack["stiffness"], rack["damping"], rack["pinion_radius"], rack["c_factor"]
    tau = excitation["duration"]
    tanh = math.tanh

    def rhs(t, s):
        th_sw, th_ww, th_wg, th_em, x_r, w_sw, w_ww, w_wg, w_em, v_r = s
        t_em = amplitude if 0.0 <= t < tau else 0.0  # Eq. 4.5 (right-continuous)
        dh = r_wg * th_wg * sg - r_ww * th_ww * cg  # Eq. 3.17 (total form)
        n1 = k_c * max(h0 + dh, 0.0)  # Eq. 3.19
        n2 = k_c * max(h0 - dh, 0.0)  # Eq. 3.18
        f_c, f_n = n1 - n2, n1 + n2  # Eqs. 3.22, 3.23
        v = r_wg * w_wg * cg + r_ww * w_ww * sg  # sliding velocity along the thread
        mu_f_n = mu_max * tanh(sharp * v) * f_n  # Eqs. 3.20, 3.21, 3.26
        t_cwg = r_wg * (-f_c * sg * cb - mu_f_n * cg)  # Eqs. 3.24, 3.27
        t_cww = r_ww * (f_c * cg * cb - mu_f_n * sg)  # Eqs. 3.25, 3.28
        torsion = k_tb * (th_sw - th_ww)
        shaft = k_ms * (th_em - th_wg) + c_ms * (w_em - w_wg)
        stretch = c_f * th_ww - x_r
        return [
            w_sw, w_ww, w_wg, w_em, v_r,
            (-torsion - c_sw * w_sw) / j_sw,  # Eq. 3.1 (T_dr = 0)
            (torsion - r_p * k_r * stretch - c_ww * w_ww + t_cww) / j_ww,  # Eq. 3.2
            (shaft + t_cwg) / j_wg,  # Eq. 3.3
            (t_em - shaft - c_em * w_em) / j_em,  # Eq. 3.4
            (k_r * stretch - c_r * v_r) / m_r,  # Eq. 3.5 (F_r = 0)
        ]

    return rhs, tau


def run(method, rhs, tau, t_end, rtol, atol):
    x = np.zeros(10)
    steps = nfev = njev = 0
    for a, b in ((0.0, tau), (tau, t_end)):
        sol = solve_ivp(rhs, (a, b), x, method=method, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"{method}: {sol.message}")
        x = sol.y[:, -1]
        steps += len(sol.t) - 1
        nfev += sol.nfev
        njev += sol.njev
    return x, steps, nfev, njev


def main():
    root = pathlib.Path(__file__).resolve().parent.parent
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", default=str(root / "params" / "paper.toml"))
    ap.add_argument("--methods", default="LSODA,Radau")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-8)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--repeat", type=int, default=1, help="report the best of this many runs")
    ap.add_argument("--reference", type=float, default=RK4_1E6_FINAL_ANGLE,
                    help="theta_sw(5 s) of steerfeel's RK4 at dt 1e-6 s on these parameters [rad]")
    args = ap.parse_args()
    eps, excitation = load_params(args.params)
    rhs, tau = make_rhs(eps, excitation, excitation["reference_amplitude"])
    print(f"EPS, pulse {excitation['reference_amplitude']} N m for {tau} s, {args.t_end} s, "
          f"rtol {args.rtol:g}, atol {args.atol:g}")
    for method in args.methods.split(","):
        best = math.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            x, steps, nfev, njev = run(method, rhs, tau, args.t_end, args.rtol, args.atol)
            best = min(best, time.perf_counter() - t0)
        rel = abs(x[0] - args.reference) / abs(args.reference)
        print(f"{method:6s} time {best * 1e3:9.1f} ms  steps {steps:7d}  rhs evals {nfev:8d}  "
              f"jacobians {njev:5d}  theta_sw({args.t_end:g} s) = {x[0]:.12f} rad  "
              f"rel. to RK4 dt 1e-6: {rel:.2e}")


if __name__ == "__main__":
    main()
