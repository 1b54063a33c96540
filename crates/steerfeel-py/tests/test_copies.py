"""Copies and pickles: a Signal pickles to an equal signal; a Simulator copies (copy.copy,
copy.deepcopy) and pickles with its whole state (time, state vector, held inputs, parameters,
solver), and the copy continues bit for bit as the original; a Simulator used by two threads at
once refuses the second with a RuntimeError that says so."""

import copy
import pickle
import threading
import time

import numpy as np
import pytest

import steerfeel as sf


SIGNALS = [
    sf.Signal.zero(),
    sf.Signal.pulse(4.5),
    sf.Signal.pulse(-2.0, duration=0.2, start=0.1),
    sf.Signal.step(1.5, start=0.3),
    sf.Signal.ramp(10.0),
    sf.Signal.ramp(-3.0, duration=0.4, start=0.05),
    sf.Signal.sine(2.0, 1.5, start=0.1),
    sf.Signal.table([[0.0, 0.0], [0.05, 3.0], [0.2, 3.0], [0.3, -1.0]]),
]


@pytest.mark.parametrize("signal", SIGNALS, ids=repr)
def test_a_signal_pickles_to_an_equal_signal(signal):
    back = pickle.loads(pickle.dumps(signal))
    assert back == signal and repr(back) == repr(signal)
    t = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_array_equal(back(t), signal(t))
    assert copy.copy(signal) == signal and copy.deepcopy(signal) == signal
    # The pulse of the parameter set's duration stays one: simulate takes the set's.
    if repr(signal) == "Signal.pulse(4.5, start=0)":
        p = sf.Parameters()
        p["excitation.duration"] = 0.2
        a = sf.simulate("hwa", signal, params=p, t_end=0.5)
        b = sf.simulate("hwa", back, params=p, t_end=0.5)
        np.testing.assert_array_equal(a["theta_sw"], b["theta_sw"])


def test_a_bad_pickled_signal_is_refused():
    from steerfeel._native import _restore_signal

    with pytest.raises(sf.SteerfeelError, match="expected 3"):
        _restore_signal("pulse", [1.0])
    with pytest.raises(sf.SteerfeelError, match="times must increase"):
        _restore_signal("table", [0.0, 0.0], [1.0, 2.0])
    with pytest.raises(sf.SteerfeelError, match="form `wave`"):
        _restore_signal("wave", [])


def drive(sims, k0, k1, torque):
    """Advances every simulator through the 1 ms samples k0+1 .. k1, the same held inputs."""
    for k in range(k0 + 1, k1 + 1):
        for sim in sims:
            sim.set_input("T_em", torque(k))
            sim.advance(k * 1e-3)


SOLVERS = [dict(dt=1e-5), dict(solver="dopri5"), dict(solver="rodas4", rtol=1e-7)]


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda s: s.get("solver", "rk4"))
@pytest.mark.parametrize("system", ["eps", "hwa", "rwa"])
def test_a_copy_and_a_pickle_continue_bit_for_bit_as_the_original(system, solver):
    params = sf.Parameters()
    params["hwa.steering_wheel.inertia"] = 0.05  # an override, which the copy must keep
    sim = sf.Simulator(system, params, **solver)
    torque = lambda k: 4.5 if k <= 125 else -1.0  # noqa: E731
    drive([sim], 0, 80, torque)
    copies = [copy.copy(sim), copy.deepcopy(sim), pickle.loads(pickle.dumps(sim)), sim.copy()]
    for c in copies:
        assert c.time == sim.time and c.inputs == sim.inputs and c.system == sim.system
        np.testing.assert_array_equal(c.state, sim.state)
        assert c.params == sim.params and c.params.is_overridden("hwa.steering_wheel.inertia")
        assert c.solver == sim.solver
    # Through the pulse's end and beyond: the same held inputs give the same bits (the steppers
    # keep nothing between calls but the time and the state).
    drive([sim, *copies], 80, 300, torque)
    for c in copies:
        assert c.time == sim.time
        np.testing.assert_array_equal(c.state, sim.state)
    assert np.abs(sim.state).max() > 1e-3, "the model must move"
    # Independent: a copy that goes on alone leaves the original where it was.
    t, x = sim.time, sim.state
    copies[0].advance(0.4)
    assert sim.time == t and np.array_equal(sim.state, x)
    # A copy keeps the step counts; a pickle counts from its restoring.
    assert copies[0].stats != sim.stats and copies[3].stats == sim.stats


def test_a_simulator_used_by_two_threads_at_once_refuses_the_second():
    sim = sf.Simulator("eps", dt=1e-6)
    sim.set_input("T_em", 1.0)
    started = threading.Event()

    def long_advance():
        started.set()
        sim.advance(2.0)  # two million RK4 steps: a second or more with the GIL released

    worker = threading.Thread(target=long_advance)
    worker.start()
    started.wait()
    refused = None
    deadline = time.monotonic() + 5.0
    while worker.is_alive() and time.monotonic() < deadline:
        try:
            sim.time
        except RuntimeError as e:
            refused = e
            break
        time.sleep(0.01)
    worker.join()
    assert refused is not None, "the second thread's call was not refused"
    assert "in use by another thread" in str(refused) and "Already" not in str(refused)
    assert not isinstance(refused, sf.SimulationError)
    # Once the first call returned, the simulator serves any thread again.
    assert sim.time == 2.0
    other = threading.Thread(target=lambda: sim.advance(2.001))
    other.start()
    other.join()
    assert sim.time == 2.001
