"""The stepwise Simulator from Python: stepped per sample with held inputs it is simulate() bit
for bit (RK4), inputs by port name or symbol, state by name, reset; misuse raises."""

import numpy as np
import pytest

import steerfeel as sf

INTERVAL = 1e-3
SAMPLES = 501  # 0 to 0.5 s


def stepped(system, torque, params=None, **solver):
    """The states of a Simulator stepped one sample at a time, the torque's value at the start
    of each interval held over it (the paper's pulse does not switch inside an interval)."""
    sim = sf.Simulator(system, params, **solver)
    rows = [sim.state]
    for k in range(1, SAMPLES):
        t0, t1 = (k - 1) * INTERVAL, k * INTERVAL
        sim.set_input("motor_torque", torque(t0))
        sim.advance(t1)
        assert sim.time == t1
        rows.append(sim.state)
    return sim, np.array(rows)


@pytest.mark.parametrize("system", ["eps", "hwa", "rwa"])
def test_stepping_per_sample_is_simulate_bit_for_bit_with_rk4(system):
    pulse = sf.Signal.pulse(4.5, duration=0.125)
    sim, rows = stepped(system, pulse, dt=1e-5)
    traj = sf.simulate(system, pulse, t_end=0.5, dt=1e-5)
    assert sim.state_names == list(traj)[1 : 1 + len(sim.state_names)]
    np.testing.assert_array_equal(rows, np.column_stack([traj[k] for k in sim.state_names]))
    assert np.abs(rows[-1]).max() > 0.1, "the model must move"
    assert sim.stats["accepted_steps"] == 50_000 and sim.stats["rejected_steps"] == 0


def test_ports_state_reset_and_interpolation():
    hwa = sf.Simulator("hwa", solver="dopri5")
    assert hwa.system == "hwa" and hwa.ports == ["motor_torque", "driver_torque"]
    hwa.set_inputs({"T_em": 3.26, "T_dr": 0.5})
    assert hwa.inputs == {"motor_torque": 3.26, "driver_torque": 0.5}
    hwa.set_inputs([1.0, 0.0])
    assert hwa.input("T_em") == 1.0
    for k in range(1, 101):
        hwa.advance(k * 1e-3)
    first = hwa.state_dict()
    assert first["theta_sw"] > 0.0 and list(first) == hwa.state_names
    # Back to rest, and the same steps give the same state.
    hwa.reset()
    assert hwa.time == 0.0 and not hwa.state.any() and hwa.inputs["motor_torque"] == 0.0
    hwa.set_input("motor_torque", 1.0)
    for k in range(1, 101):
        hwa.advance(k * 1e-3)
    assert hwa.state_dict() == first
    # set_state then continue; step() advances by dt.
    hwa.set_state(0.0, np.zeros(8))
    hwa.step(0.01)
    assert hwa.time == pytest.approx(0.01)
    # A ramped input ends on its end values, held afterwards.
    hwa.advance_interpolated(0.02, [2.0, 0.0])
    assert hwa.inputs == {"motor_torque": 2.0, "driver_torque": 0.0}


def test_misuse_raises_and_leaves_the_simulator_usable():
    hwa = sf.Simulator("hwa")
    hwa.advance(0.01)
    with pytest.raises(sf.SteerfeelError, match="cannot step backwards: asked for t = 0.005 s from t = 0.01 s"):
        hwa.advance(0.005)
    with pytest.raises(sf.SteerfeelError, match="cannot step backwards"):
        hwa.step(-1e-3)
    with pytest.raises(sf.SteerfeelError, match="the HWA has no input port `rack_force`"):
        hwa.set_input("F_r", 100.0)
    with pytest.raises(sf.SteerfeelError, match="the HWA has no input port `rack_force`"):
        hwa.set_inputs({"T_em": 1.0, "rack_force": 100.0})
    assert hwa.input("T_em") == 0.0, "nothing set when one port is refused"
    with pytest.raises(sf.SteerfeelError, match="unknown port `torque`"):
        hwa.set_input("torque", 1.0)
    with pytest.raises(sf.SteerfeelError, match="expected a finite number"):
        hwa.set_input("T_em", float("nan"))
    with pytest.raises(sf.SteerfeelError, match="expected a finite number"):
        hwa.advance(float("inf"))
    with pytest.raises(sf.SteerfeelError, match="inputs: expected 2 values, got 3"):
        hwa.set_inputs([1.0, 2.0, 3.0])
    with pytest.raises(sf.SteerfeelError, match="state: expected 8 values, got 10"):
        hwa.set_state(0.0, np.zeros(10))
    with pytest.raises(sf.SteerfeelError, match="unknown system"):
        sf.Simulator("sbw")
    hwa.advance(0.02)
    assert hwa.time == 0.02


def test_a_diverging_step_raises_simulation_error():
    eps = sf.Simulator("eps", dt=5e-3)
    eps.set_input("T_em", 4.5)
    with pytest.raises(sf.SimulationError, match="diverged"):
        for k in range(1, 1001):
            eps.advance(k * 5e-3)
    eps.reset()
    assert eps.time == 0.0 and not eps.state.any()


def lugre_params():
    """The embedded set with the LuGre law at every worm contact (its default [eps.lugre])."""
    text = sf.Parameters().to_toml()
    assert "[eps.worm_drive]\n" in text
    return sf.Parameters.from_toml(text.replace("[eps.worm_drive]\n", '[eps.worm_drive]\nfriction_law = "lugre"\n', 1))


@pytest.mark.parametrize("system", ["eps", "hwa", "rwa"])
def test_a_lugre_set_steps_its_lugre_model_as_simulate_does(system):
    # The Simulator runs the set's friction law, the bristle deflection z its last state, and
    # stepped per sample with held inputs it is simulate() bit for bit (RK4; at 1 us, as the
    # bristles' stiffness sigma_0 needs: 10 us diverges).
    params = lugre_params()
    pulse = sf.Signal.pulse(4.5, duration=0.125)
    sim, rows = stepped(system, pulse, params, dt=1e-6)
    assert sim.state_names[-1] == "z"
    traj = sf.simulate(system, pulse, params=params, t_end=0.5, dt=1e-6)
    assert sim.state_names == list(traj)[1 : 1 + len(sim.state_names)]
    np.testing.assert_array_equal(rows, np.column_stack([traj[k] for k in sim.state_names]))
    assert np.abs(rows[:, -1]).max() > 0.0, "the bristles must deflect"
