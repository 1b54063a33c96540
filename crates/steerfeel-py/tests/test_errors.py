"""Python's exceptions follow the library's classification of its errors, as the command line's
exit codes do: a run that fails on valid input is a SimulationError (exit code 1), bad input a
SteerfeelError (exit code 2)."""

import pytest

import steerfeel as sf


def _car_without_driver(run_cli, tmp_path):
    """The embedded car file with the steering robot's stiffness and damping 0: a valid car whose
    driver puts no torque on the wheel, so at parking the wheel does not move."""
    text = run_cli("params", "--car")
    lines = []
    in_driver = False
    for line in text.splitlines():
        if line.startswith("["):
            in_driver = line.strip() == "[driver]"
        key = line.split("=")[0].strip()
        if in_driver and key in ("stiffness", "damping"):
            line = f"{key} = 0.0"
        lines.append(line)
    path = tmp_path / "car.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_an_analysis_that_fails_is_a_simulation_error_as_the_command_line_exits_1(run_cli, tmp_path):
    car = _car_without_driver(run_cli, tmp_path)
    with pytest.raises(sf.SimulationError, match="parking analysis: the steering wheel angle does not move"):
        sf.feel("parking", car=car)
    # Not bad input: a SimulationError is a RuntimeError, not the ValueError of SteerfeelError.
    with pytest.raises(RuntimeError):
        sf.feel("parking", car=car)
    assert not issubclass(sf.SimulationError, ValueError)


def test_bad_input_is_a_steerfeel_error():
    with pytest.raises(sf.SteerfeelError, match="unknown parameter path `eps.rack.dampin`, did you mean"):
        sf.Parameters().set("eps.rack.dampin", 1.0)


def test_a_missing_file_is_a_file_not_found_error_with_its_path(tmp_path):
    missing = tmp_path / "nowhere.toml"
    calls = [
        lambda: sf.Parameters(missing),
        lambda: sf.Parameters.from_file(str(missing)),
        lambda: sf.simulate("eps", 1.0, params=missing),
        lambda: sf.feel("weave", car=missing),
        lambda: sf.Signal.table_csv(tmp_path / "nowhere.csv"),
    ]
    for call in calls:
        with pytest.raises(FileNotFoundError) as e:
            call()
        assert e.value.filename in (str(missing), str(tmp_path / "nowhere.csv"))
        assert e.value.filename in str(e.value) and e.value.errno == 2
    results = sf.scaling.Design.given([[1.0]], factors=["J_em"]).run(dt=2e-4)
    with pytest.raises(FileNotFoundError):
        results.write_points(tmp_path / "no" / "such" / "folder" / "points.csv")


def test_messages_do_not_carry_an_exception_class_name():
    import re

    import numpy as np

    bad_calls = [
        lambda: sf.simulate("eps", [["a", "b"]]),
        lambda: sf.simulate("eps", float("nan")),
        lambda: sf.simulate("eps", np.zeros((3, 3))),
        lambda: sf.simulate("epss", 1.0),
        lambda: sf.Signal.table([[0.0, 1.0], [0.0, 2.0]]),
        lambda: sf.Parameters().set("eps.rack.dampin", 1.0),
        lambda: sf.feel("zigzag"),
        lambda: sf.Simulator("hwa").set_input("F_r", 1.0),
        lambda: sf.scaling_coefficients([["x"] * 9]),
    ]
    for call in bad_calls:
        with pytest.raises(Exception) as e:
            call()
        # No "ValueError:", "TypeError:", "SteerfeelError:" ... inside the text.
        assert not re.search(r"\b\w*(Error|Exception):", str(e.value)), str(e.value)


def test_an_rk4_step_longer_than_the_sampling_interval_is_refused_with_both_values():
    with pytest.raises(sf.SteerfeelError, match=r"dt = 0\.005 s is longer than sample = 0\.001 s"):
        sf.simulate("eps", 1.0, dt=5e-3)
    with pytest.raises(sf.SteerfeelError, match=r"dt = 0\.002 s is longer than sample = 0\.001 s"):
        sf.scaling_coefficient(dt=2e-3)
    with pytest.raises(sf.SteerfeelError, match=r"dt = 0\.002 s is longer than sample = 0\.0005 s"):
        sf.run_experiment(dt=2e-3, sample=5e-4)
    with pytest.raises(sf.SteerfeelError, match="longer than sample"):
        sf.scaling.Design.given([[1.0]], factors=["J_em"]).run(dt=2e-3)
    # dt equal to the interval is taken: one step per sample.
    run = sf.simulate("hwa", 1.0, dt=1e-3, t_end=0.01)
    assert len(run["t"]) == 11
