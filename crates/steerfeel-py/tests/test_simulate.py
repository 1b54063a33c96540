"""simulate() from Python: the same numbers as `steerfeel simulate`, bit for bit, for every input
form; physics that must hold (rest stays at rest, the mirror image); bad calls raise."""

import pickle

import numpy as np
import pytest

import steerfeel as sf


def cli_trajectory(run_cli, tmp_path, *args):
    out = tmp_path / "traj.csv"
    run_cli("simulate", *args, "--velocities", "--out", str(out))
    return np.genfromtxt(out, delimiter=",", names=True)


def assert_same_columns(cli, py):
    # The command line writes t and the states; the dict adds the inputs and derived torques.
    assert list(py)[: len(cli.dtype.names)] == list(cli.dtype.names)
    for name in cli.dtype.names:
        # The CLI writes shortest round-trip decimals: parsing them back gives the same bits.
        np.testing.assert_array_equal(py[name], cli[name], err_msg=name)


@pytest.mark.parametrize("system", ["eps", "hwa", "rwa"])
def test_the_pulse_gives_the_command_lines_trajectory_bit_for_bit(run_cli, tmp_path, system):
    cli = cli_trajectory(run_cli, tmp_path, "--system", system, "--amplitude", "4.5", "--t-end", "1")
    # No duration: the parameter set's excitation.duration (125 ms), as on the command line.
    py = sf.simulate(system, sf.Signal.pulse(4.5), t_end=1.0)
    assert_same_columns(cli, py)
    assert py["t"][0] == 0.0 and py["t"][-1] == 1.0 and len(py["t"]) == 1001
    assert np.max(np.abs(py["theta_sw" if system != "rwa" else "theta_ww"])) > 0.1


def test_every_input_form_and_solver_matches_the_command_line(run_cli, tmp_path):
    forms = [
        (["--input", "step", "--amplitude", "2", "--start", "0.1"], sf.Signal.step(2.0, start=0.1)),
        (["--input", "ramp", "--rate", "10", "--duration", "0.3"], sf.Signal.ramp(10.0, duration=0.3)),
        (["--input", "sine", "--amplitude", "3", "--frequency", "2"], sf.Signal.sine(3.0, 2.0)),
    ]
    for args, signal in forms:
        cli = cli_trajectory(run_cli, tmp_path, "--system", "hwa", "--t-end", "0.5", *args)
        assert_same_columns(cli, sf.simulate("hwa", signal, t_end=0.5))
    for args, kw in [(["--dt", "1e-4"], dict(dt=1e-4)), (["--solver", "rodas4", "--rtol", "1e-7"], dict(solver="rodas4", rtol=1e-7))]:
        cli = cli_trajectory(run_cli, tmp_path, "--system", "eps", "--amplitude", "4.5", "--t-end", "0.5", *args)
        assert_same_columns(cli, sf.simulate("eps", sf.Signal.pulse(4.5), t_end=0.5, **kw))


def test_a_numpy_torque_table_is_the_command_lines_table(run_cli, tmp_path):
    table = np.array([[0.0, 0.0], [0.05, 3.0], [0.2, 3.0], [0.3, -1.0]])
    csv = tmp_path / "torque.csv"
    np.savetxt(csv, table, delimiter=",", header="t,T_em", comments="", fmt="%.17g")
    cli = cli_trajectory(run_cli, tmp_path, "--system", "eps", "--input", "table", "--table", str(csv), "--t-end", "0.6")
    for form in (table, table.tolist(), sf.Signal.table(table), sf.Signal.table(table[:, 0], table[:, 1]), sf.Signal.table_csv(csv)):
        assert_same_columns(cli, sf.simulate("eps", form, t_end=0.6))
    # A driver torque table and a rack force table too.
    cli = cli_trajectory(
        run_cli, tmp_path, "--system", "eps", "--amplitude", "1", "--driver-torque", str(csv), "--rack-force", str(csv), "--t-end", "0.4"
    )
    py = sf.simulate("eps", sf.Signal.pulse(1.0), driver_torque=table, rack_force=table, t_end=0.4)
    assert_same_columns(cli, py)


def test_rest_stays_at_rest_and_a_negated_input_mirrors_the_motion():
    for system in sf.SYSTEMS:
        still = sf.simulate(system, None, t_end=0.5)
        for name, column in still.items():
            if name != "t":
                assert np.all(column == 0.0), (system, name)
        # The models are odd in their inputs (friction is odd in the sliding velocity): the
        # mirrored input gives exactly the mirrored trajectory.
        up = sf.simulate(system, sf.Signal.pulse(4.5), t_end=0.5)
        down = sf.simulate(system, sf.Signal.pulse(-4.5), t_end=0.5)
        for name in up:
            if name != "t":
                np.testing.assert_array_equal(down[name], -up[name], err_msg=(system, name))


def test_bad_calls_raise_steerfeel_error_with_the_reason():
    with pytest.raises(sf.SteerfeelError, match="unknown system `epss`"):
        sf.simulate("epss", 1.0)
    with pytest.raises(sf.SteerfeelError, match=r"shape \(n, 2\), got shape \[3, 3\]"):
        sf.simulate("eps", np.zeros((3, 3)))
    with pytest.raises(sf.SteerfeelError, match=r"shape \(n, 2\), got shape \[4\]"):
        sf.simulate("eps", np.zeros(4))
    with pytest.raises(sf.SteerfeelError, match="row 2: t = NaN"):
        sf.simulate("eps", np.array([[0.0, 1.0], [np.nan, 2.0]]))
    with pytest.raises(sf.SteerfeelError, match="row 2: t = 0.1, value = NaN"):
        sf.Signal.table([[0.0, 1.0], [0.1, np.nan]])
    with pytest.raises(sf.SteerfeelError, match="times must increase"):
        sf.Signal.table([[0.0, 1.0], [0.0, 2.0]])
    with pytest.raises(sf.SteerfeelError, match="array of numbers"):
        sf.simulate("eps", [["a", "b"]])
    with pytest.raises(sf.SteerfeelError, match="the HWA has no input port `rack_force`"):
        sf.simulate("hwa", 1.0, rack_force=100.0)
    with pytest.raises(sf.SteerfeelError, match="no rtol/atol with the rk4 solver"):
        sf.simulate("eps", 1.0, dt=1e-5, rtol=1e-6)
    with pytest.raises(sf.SteerfeelError, match="one of rk4, dopri5, rodas4"):
        sf.simulate("eps", 1.0, solver="euler")
    with pytest.raises(sf.SteerfeelError, match="duration"):
        sf.Signal.pulse(1.0, duration=-0.1)
    with pytest.raises(sf.SteerfeelError, match="t_end"):
        sf.simulate("eps", 1.0, t_end=float("nan"))
    with pytest.raises(sf.SteerfeelError, match="samples, more than"):
        sf.simulate("eps", 1.0, t_end=1e6, sample=1e-6)


def test_a_diverging_run_raises_simulation_error_with_time_and_variable():
    # RK4 at 5 ms is far beyond the stability limit of the worm's contact mode.
    with pytest.raises(sf.SimulationError, match=r"diverged at t = .* s: state `\w+` became") as e:
        sf.simulate("eps", sf.Signal.pulse(4.5), dt=5e-3, sample=5e-3, t_end=1.0)
    assert isinstance(e.value, RuntimeError) and not isinstance(e.value, ValueError)


def test_a_signal_evaluates_as_the_simulation_sees_it():
    pulse = sf.Signal.pulse(4.5, duration=0.125)
    np.testing.assert_array_equal(pulse(np.array([0.0, 0.1249, 0.125, 1.0])), [4.5, 4.5, 0.0, 0.0])
    assert sf.Signal.ramp(2.0, duration=1.0)(5.0) == 2.0
    assert sf.Signal.table([[0.0, 0.0], [1.0, 2.0]])(0.25) == 0.5


def test_the_inputs_the_derived_torques_and_every_columns_unit_come_with_the_states():
    p = sf.Parameters()
    pulse = sf.Signal.pulse(4.5)
    run = sf.simulate("eps", pulse, driver_torque=0.5, rack_force=100.0, t_end=0.5)
    states = sf.Simulator("eps").state_names
    assert list(run) == ["t", *states, "motor_torque", "driver_torque", "rack_force", "torsion_bar_torque", "motor_shaft_torque"]
    # The inputs as the run saw them at each sample (right-continuous: the pulse's end is 0).
    np.testing.assert_array_equal(run["motor_torque"], pulse(run["t"]))
    assert run["motor_torque"][125] == 0.0 and run["motor_torque"][124] == 4.5
    assert np.all(run["driver_torque"] == 0.5) and np.all(run["rack_force"] == 100.0)
    # Eqs. 3.1-3.2: k_tb (theta_sw - theta_ww); Eqs. 3.3-3.4: k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg).
    # The same products in the same order: equal to the last bit.
    k_tb = p["eps.torsion_bar.stiffness"]
    np.testing.assert_array_equal(run["torsion_bar_torque"], k_tb * (run["theta_sw"] - run["theta_ww"]))
    shaft = p["eps.motor.shaft_stiffness"] * (run["theta_em"] - run["theta_wg"]) + p["eps.motor.shaft_damping"] * (run["omega_em"] - run["omega_wg"])
    np.testing.assert_array_equal(run["motor_shaft_torque"], shaft)
    assert run.units == {
        "t": "s", "theta_sw": "rad", "theta_ww": "rad", "theta_wg": "rad", "theta_em": "rad", "x_r": "m",
        "omega_sw": "rad/s", "omega_ww": "rad/s", "omega_wg": "rad/s", "omega_em": "rad/s", "v_r": "m/s",
        "motor_torque": "N m", "driver_torque": "N m", "rack_force": "N",
        "torsion_bar_torque": "N m", "motor_shaft_torque": "N m",
    }
    # A plain dict of arrays otherwise: it pickles with its units.
    back = pickle.loads(pickle.dumps(run))
    assert back.units == run.units and set(back) == set(run)
    rwa = sf.simulate("rwa", 1.0, t_end=0.1)
    assert "torsion_bar_torque" not in rwa and "driver_torque" not in rwa and set(rwa.units) == set(rwa)
    hwa = sf.simulate("hwa", 1.0, t_end=0.1, params=lugre_params())
    assert hwa.units["z"] == "m" and set(hwa.units) == set(hwa)


def lugre_params():
    text = sf.Parameters().to_toml()
    return sf.Parameters.from_toml(text.replace("[eps.worm_drive]\n", '[eps.worm_drive]\nfriction_law = "lugre"\n', 1))


def test_a_run_from_a_given_state_continues_the_run_that_reached_it():
    # The HWA at rest under a step: run 0.3 s, then from that state and with the step still on
    # (a constant), 0.2 s more; RK4's steps are the same (equal steps per sample), so the second
    # run's end is the first run's state at 0.5 s up to the round-off of the shifted time grid.
    full = sf.simulate("hwa", 2.0, t_end=0.5, dt=1e-4)
    names = sf.Simulator("hwa").state_names
    at = 300
    x0 = [full[n][at] for n in names]
    rest = sf.simulate("hwa", 2.0, t_end=0.2, dt=1e-4, x0=x0)
    for n in names:
        np.testing.assert_allclose(rest[n], full[n][at:], rtol=1e-9, atol=1e-12, err_msg=n)
        assert rest[n][0] == full[n][at]
    # By name: the others are 0; at rest with no input, a twisted torsion bar springs back.
    twisted = sf.simulate("hwa", None, t_end=0.2, x0={"theta_sw": 0.1})
    assert twisted["theta_sw"][0] == 0.1 and twisted["theta_ww"][0] == 0.0
    assert twisted["torsion_bar_torque"][0] == pytest.approx(0.1 * sf.Parameters()["hwa.torsion_bar.stiffness"])
    assert abs(twisted["theta_sw"][-1] - twisted["theta_ww"][-1]) < 0.1
    with pytest.raises(sf.SteerfeelError, match="x0: expected 8 values"):
        sf.simulate("hwa", None, x0=np.zeros(10))
    with pytest.raises(sf.SteerfeelError, match="no state `x_r`"):
        sf.simulate("hwa", None, x0={"x_r": 0.01})
    with pytest.raises(sf.SteerfeelError, match="x0: theta_sw = NaN: expected a finite number"):
        sf.simulate("hwa", None, x0={"theta_sw": float("nan")})


def test_an_output_grid_gives_those_samples_of_the_run():
    pulse = sf.Signal.pulse(4.5)
    fine = sf.simulate("eps", pulse, t_end=1.0, sample=1e-3)
    # numpy.linspace(0, 1, 101): every tenth sample of the 1 ms run's, the same steps (the
    # default Dopri5 samples by dense output, RK4 steps equally between samples: here Dopri5).
    grid = sf.simulate("eps", pulse, t_eval=np.linspace(0.0, 1.0, 101))
    np.testing.assert_array_equal(grid["t"], np.linspace(0.0, 1.0, 101))
    np.testing.assert_allclose(grid["theta_sw"], fine["theta_sw"][::10], rtol=1e-6, atol=1e-9)
    # A grid that starts later: the samples from its first time on.
    late = sf.simulate("eps", pulse, t_eval=np.arange(50, 101) * 0.01)
    assert late["t"][0] == 0.5 and len(late["t"]) == 51
    np.testing.assert_array_equal(late["theta_sw"], grid["theta_sw"][50:])
    with pytest.raises(sf.SteerfeelError, match="not on the uniform grid"):
        sf.simulate("eps", pulse, t_eval=[0.0, 0.1, 0.3])
    with pytest.raises(sf.SteerfeelError, match="not both"):
        sf.simulate("eps", pulse, t_eval=[0.0, 0.1], t_end=1.0)
    with pytest.raises(sf.SteerfeelError, match="at least 2"):
        sf.simulate("eps", pulse, t_eval=[0.5])
