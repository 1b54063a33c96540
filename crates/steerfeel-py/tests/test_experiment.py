"""run_experiment() from Python: the figures of `steerfeel paper --json`, equal on every key they
share (the dict adds the trajectories)."""

import json

import numpy as np
import pytest

import steerfeel as sf


def test_the_experiment_is_the_command_lines_json(run_cli):
    cli = json.loads(run_cli("--quiet", "paper", "--json"))
    py = sf.run_experiment()
    shared = set(cli) & set(py)
    # Every key of the JSON is in the dict; the dict adds only the two trajectories.
    assert shared == set(cli)
    assert set(py) - shared == {"reference_trajectory", "best_trajectory"}
    for key in sorted(shared):
        # serde_json prints shortest round-trip numbers, so equal floats compare equal.
        assert py[key] == cli[key], key
    assert py["criterion_met"] is True
    assert py["best"]["mean_relative_error_pct"] <= py["criterion_pct"]
    assert len(py["family"]) == 13 and py["family"][8]["paper_error_pct"] == 4.568


def test_the_experiment_takes_the_command_lines_settings(run_cli, tmp_path):
    params = sf.Parameters()
    params["eps.rack.damping"] = 1.2 * params["eps.rack.damping"]
    f = tmp_path / "damped.toml"
    f.write_text(params.to_toml())
    args = ["--quiet", "paper", "--json", "--params", str(f), "--amplitudes", "2,3,4", "--solver", "rk4", "--dt", "1e-4", "--tau-fraction", "0.6231"]
    cli = json.loads(run_cli(*args))
    py = sf.run_experiment(params, amplitudes=[2.0, 3.0, 4.0], dt=1e-4, tau_fraction=0.6231)
    for key in cli:
        assert py[key] == cli[key], key
    assert py["solver"] == "rk4" and py["dt"] == 1e-4 and py["rtol"] is None


def test_the_trajectories_are_the_reference_and_the_refined_best():
    r = sf.run_experiment()
    ref, best = r["reference_trajectory"], r["best_trajectory"]
    assert "x_r" in ref and "x_r" not in best  # the EPS has a rack, the HWA none
    # The reference is the EPS under the paper's pulse (stage a), sampled at 1 ms.
    eps = sf.simulate("eps", sf.Signal.pulse(4.5, duration=0.125), t_end=ref["t"][-1])
    np.testing.assert_array_equal(ref["theta_sw"], eps["theta_sw"])
    hwa = sf.simulate("hwa", sf.Signal.pulse(r["best"]["amplitude"], duration=0.125), t_end=best["t"][-1])
    np.testing.assert_array_equal(best["theta_sw"], hwa["theta_sw"])


def test_bad_settings_raise_before_any_run():
    with pytest.raises(sf.SteerfeelError, match="tau_fraction"):
        sf.run_experiment(tau_fraction=1.5)
    with pytest.raises(sf.SteerfeelError):
        sf.run_experiment(amplitudes=[])
