"""calibrate() and identify() from Python: equal to `steerfeel calibrate --json` and `steerfeel
identify --json` on every key they share (both print the library's one JSON builder; the fits
are deterministic, so the comparisons are exact), with the fitted set as a Parameters equal to
the command's --out file."""

import json

import pytest

import steerfeel as sf

# A small fit: the HWA motor damping to a tau_HWA of 0.95 s on one amplitude, RK4 at 0.1 ms,
# twelve evaluations (about a second).
SPEC = """
[settings]
dt = 1e-4
amplitudes = [3.2769]
max_evaluations = 12
restarts = 0

[[parameter]]
path = "hwa.motor.damping"
lower = 1e-4
upper = 1e-2

[[target]]
kind = "tau_hwa"
value = 0.95
"""

# The identification's free parameters (two of the five the README's bench recovers).
FREE = ["hwa.motor.damping", "hwa.steering_wheel.inertia"]


def test_calibrate_is_the_command_lines_json_and_fitted_file(run_cli, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    out = tmp_path / "fitted.toml"
    cli = json.loads(run_cli("--quiet", "calibrate", "--spec", str(spec), "--out", str(out), "--json"))
    py = sf.calibrate(spec)
    assert set(py) - set(cli) == {"params"} and set(cli) - set(py) == set()
    for key in cli:
        assert py[key] == cli[key], key
    assert py["evaluations"] == 12 and py["cost"] < py["start_cost"]
    fitted = py["parameters"][0]["fitted"]
    assert py["params"]["hwa.motor.damping"] == fitted
    assert dict(py["params"]) == dict(sf.Parameters(out))
    # A solver keyword replaces the spec's, as --dt does.
    cli = json.loads(run_cli("--quiet", "calibrate", "--spec", str(spec), "--out", str(out), "--dt", "2e-4", "--json"))
    py = sf.calibrate(spec, dt=2e-4)
    assert {k: py[k] for k in cli} == cli


def test_bad_calibrations_raise(tmp_path):
    with pytest.raises(FileNotFoundError):
        sf.calibrate(tmp_path / "no-spec.toml")
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("hwa.motor.damping", "hwa.motor.dampin"))
    with pytest.raises(sf.SteerfeelError, match="hwa.motor.damping"):
        sf.calibrate(spec)


@pytest.fixture(scope="module")
def bench(run_cli, tmp_path_factory):
    """A synthetic bench log of an HWA whose motor damping is 1.3 times the default's, under
    the first 3 s of the bench protocol (its steps), noise seed 7."""
    folder = tmp_path_factory.mktemp("bench")
    truth = sf.Parameters()
    truth["hwa.motor.damping"] = 1.3 * truth["eps.motor.damping"]
    (folder / "truth.toml").write_text(truth.to_toml())
    run_cli("identify", "--protocol", "--system", "hwa", "--params", str(folder / "truth.toml"),
            "--simulate", str(folder / "full.csv"), "--seed", "7", "--out", str(folder / "protocol.csv"))
    lines = (folder / "full.csv").read_text().splitlines(keepends=True)
    (folder / "bench.csv").write_text("".join(lines[:3002]))
    return folder, truth


def test_identify_is_the_command_lines_json_and_fitted_file(run_cli, bench):
    folder, truth = bench
    out = folder / "fitted.toml"
    cli = json.loads(
        run_cli("identify", "--system", "hwa", "--data", str(folder / "bench.csv"), "--free", ",".join(FREE),
                "--scaling-samples", "20", "--out", str(out), "--json")
    )
    py = sf.identify("hwa", folder / "bench.csv", FREE, scaling_samples=20)
    assert set(py) - set(cli) == {"params"} and set(cli) - set(py) == set()
    for key in cli:
        assert py[key] == cli[key], key
    assert dict(py["params"]) == dict(sf.Parameters(out))
    est = {p["path"]: p for p in py["parameters"]}
    assert py["params"]["hwa.motor.damping"] == est["hwa.motor.damping"]["estimate"]
    # The fit finds the bench's damping (1.3 times the start) inside five standard errors: the
    # logs' noise is white, so a correct fit lies within two or three of the truth.
    d = est["hwa.motor.damping"]
    assert abs(d["estimate"] - truth["hwa.motor.damping"]) < 5 * d["std"] + 1e-12
    assert "scaling_coefficient" in py and py["converged"] is True
    # One comma-separated string and a list of one file are the same call; a given noise level
    # is the --noise option.
    same = sf.identify("hwa", [str(folder / "bench.csv")], ",".join(FREE), scaling_samples=20)
    assert same["parameters"] == py["parameters"]
    cli = json.loads(
        run_cli("identify", "--system", "hwa", "--data", str(folder / "bench.csv"), "--free", ",".join(FREE),
                "--noise", "theta_sw=1e-3", "--scaling-samples", "0", "--out", str(out), "--json")
    )
    py = sf.identify("hwa", folder / "bench.csv", FREE, noise={"theta_sw": 1e-3}, scaling_samples=0)
    assert {k: py[k] for k in cli} == cli and py["noise"]["theta_sw"] == 1e-3


def test_bad_identifications_raise(bench, tmp_path):
    folder, _ = bench
    with pytest.raises(sf.SteerfeelError, match='expected "eps", "hwa" or "rwa"'):
        sf.identify("abs", folder / "bench.csv", FREE)
    with pytest.raises(FileNotFoundError):
        sf.identify("hwa", tmp_path / "no-log.csv", FREE)
    with pytest.raises(sf.SteerfeelError, match="at least one bench log"):
        sf.identify("hwa", [], FREE)
    with pytest.raises(sf.SteerfeelError, match="hwa.motor.dampin"):
        sf.identify("hwa", folder / "bench.csv", ["hwa.motor.dampin"])
