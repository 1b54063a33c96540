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
