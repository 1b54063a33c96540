"""match() from Python: the transient phase's strategies, equal to `steerfeel match --json` on
every key they share (the dict adds the torques and angles as NumPy arrays), with `model=` as
`--model FILE`, and the written strategy's torque equal to the command's torque.csv."""

import json

import numpy as np
import pytest

import steerfeel as sf

ARRAYS = {"times", "eps_angle", "torques", "angles"}
STRATEGIES = ["scale", "filter", "emulation", "tracking", "optimal"]


def cli_match(run_cli, out, *args):
    return json.loads(run_cli("--quiet", "match", "--json", "--out", str(out), *args))


def assert_same_keys_and_values(py, cli):
    assert set(py) - set(cli) == ARRAYS
    assert set(cli) - set(py) == set()
    for key in cli:
        # serde_json prints shortest round-trip numbers on both sides: equal floats compare equal.
        assert py[key] == cli[key], key


def test_match_is_the_command_lines_json_and_torque(run_cli, tmp_path):
    cli = cli_match(run_cli, tmp_path / "cli")
    py = sf.match()
    assert_same_keys_and_values(py, cli)
    assert [s["strategy"] for s in py["strategies"]] == STRATEGIES and py["failed"] == []
    assert py["written_strategy"] == "tracking" and py["model_is_plant"] is True
    # The written strategy's torque is torque.csv's rows (shortest round-trip numbers).
    csv = np.genfromtxt(tmp_path / "cli" / "torque.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(py["torques"]["tracking"]["t"], csv["t"])
    np.testing.assert_array_equal(py["torques"]["tracking"]["T_em"], csv["T_em"])
    # Every strategy's angle is on the error samples; the scale's torque is s* times the pulse.
    for name in STRATEGIES:
        assert py["angles"][name].shape == py["times"].shape == py["eps_angle"].shape, name
    scale = py["torques"]["scale"]["T_em"]
    assert np.max(scale) == pytest.approx(py["scaling_coefficient"] * 4.5, rel=1e-12)


def test_another_model_and_settings_are_the_command_lines(run_cli, tmp_path):
    model = sf.Parameters()
    model["hwa.motor.damping"] = 1.2 * model["eps.motor.damping"]
    path = tmp_path / "model.toml"
    path.write_text(model.to_toml())
    cli = cli_match(run_cli, tmp_path / "cli", "--model", str(path), "--strategy", "emulation", "--hold", "zero", "--rate", "2000")
    for given in (path, model):
        py = sf.match("emulation", model=given, hold="zero", rate=2000.0)
        assert_same_keys_and_values(py, cli)
    assert py["model_is_plant"] is False and py["emulation_hold"] == "zero" and py["rate_hz"] == 2000.0
    # A step reference instead of the pulse, as --reference step --amplitude 3.
    cli = cli_match(run_cli, tmp_path / "step", "--reference", "step", "--amplitude", "3", "--strategy", "scale")
    assert_same_keys_and_values(sf.match("scale", reference=sf.Signal.step(3.0)), cli)


def test_bad_match_input_raises_with_the_reason():
    with pytest.raises(sf.SteerfeelError, match="one of scale, filter, emulation, tracking, optimal"):
        sf.match("magic")
    with pytest.raises(sf.SteerfeelError, match="expected \"first\" or \"zero\""):
        sf.match(hold="second")
    with pytest.raises(sf.SteerfeelError, match="rate"):
        sf.match(rate=-1.0)
