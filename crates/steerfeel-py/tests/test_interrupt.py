"""Ctrl-C (a notebook kernel's interrupt) during the long calls: a thread sends SIGINT to the
main thread (`_thread.interrupt_main`, which trips Python's SIGINT handler as the signal would)
a moment into a run of several seconds, and the call must raise KeyboardInterrupt within 1 s of
it (the native code checks for signals every 50 ms). Each run is sized to take 4 to 8 s on this
machine's two cores, so the interrupt always lands inside it."""

import _thread
import signal
import threading
import time

import numpy as np
import pytest

import steerfeel as sf
from steerfeel.scaling import Design

# When the interrupt is sent, after the call started [s]; and how soon it must raise [s].
DELAY = 0.3
WITHIN = 1.0


def seconds_to_interrupt(call):
    """Runs `call` with a SIGINT sent DELAY s in; returns how long after the signal it raised
    KeyboardInterrupt (failing if it returned without raising)."""
    sent = []

    def send():
        sent.append(time.monotonic())
        _thread.interrupt_main(signal.SIGINT)

    timer = threading.Timer(DELAY, send)
    start = time.monotonic()
    timer.start()
    try:
        call()
    except KeyboardInterrupt:
        raised = time.monotonic()
    else:
        timer.cancel()
        timer.join()
        pytest.fail(f"the call returned after {time.monotonic() - start:.2f} s without being interrupted")
    timer.join()
    assert sent, "the interrupt was not sent"
    return raised - sent[0]


LONG_CALLS = {
    # 30 s of the EPS with RK4 at 1 us: 3e7 steps, about 5 s.
    "simulate": lambda: sf.simulate("eps", sf.Signal.pulse(4.5), t_end=30.0, dt=1e-6),
    # 41 latencies of the emulation's SBW car: about 5 s.
    "feel": lambda: sf.feel("weave", strategy="emulation", latency=list(range(0, 41))),
    # One-at-a-time sweeps of Eq. 5.3's ten factors, 90 searches: about 5 s.
    "design": lambda: Design.sweep(points=9).run(),
    # A batch of 100 ratio sets: about 5 s.
    "batch": lambda: sf.scaling_coefficients(np.ones((100, 9)) * np.linspace(0.8, 1.2, 100)[:, None]),
}


@pytest.mark.parametrize("name", list(LONG_CALLS))
def test_a_long_call_raises_keyboard_interrupt_within_a_second(name):
    late = seconds_to_interrupt(LONG_CALLS[name])
    assert late < WITHIN, f"{name}: KeyboardInterrupt {late:.2f} s after the signal"


def test_the_package_works_on_after_an_interrupt():
    seconds_to_interrupt(LONG_CALLS["batch"])
    # The next call runs whole and gives the numbers of an uninterrupted one.
    again = sf.scaling_coefficients(np.ones((2, 9)), dt=2e-4)
    one = sf.scaling_coefficient(dt=2e-4)
    assert again["s"][0] == again["s"][1] == one["scaling_coefficient"]


@pytest.mark.parametrize("name", list(LONG_CALLS))
def test_the_interrupted_work_stops(name):
    # A sweep, a design and a batch run in pieces of about two points per thread (a few tenths
    # of a second), a simulation stops within a few steps of its inputs turning NaN: after the
    # interrupt the rest is not run. Over the 1.5 s after it, the process uses under 1 s of CPU
    # (the current piece's end); running on, the work would use 1.5 s (simulate, one core) to
    # 3 s (two cores).
    seconds_to_interrupt(LONG_CALLS[name])
    cpu = time.process_time()
    time.sleep(1.5)
    used = time.process_time() - cpu
    assert used < 1.0, f"{name}: {used:.2f} s of CPU in the 1.5 s after the interrupt"


def test_a_call_of_one_piece_raises_at_once_too():
    # match() (about a second here) runs on its own thread: the interrupt raises at once, the
    # run finishes there and its result is dropped.
    late = seconds_to_interrupt(lambda: sf.match())
    assert late < WITHIN, f"match: KeyboardInterrupt {late:.2f} s after the signal"
    time.sleep(1.0)  # let the dropped run end


def test_the_fits_and_the_map_raise_at_once_too(tmp_path):
    # calibrate() and the stability map are one piece each (a fit of 40 evaluations, about
    # 4 s; a map of 24 SBW runs, about 5 s): the interrupt raises at once, the work finishes on
    # its thread and its result is dropped.
    spec = tmp_path / "spec.toml"
    spec.write_text(
        "[settings]\ndt = 1e-4\namplitudes = [3.2769]\nmax_evaluations = 40\nrestarts = 0\n\n"
        '[[parameter]]\npath = "hwa.motor.damping"\nlower = 1e-4\nupper = 1e-2\n\n'
        '[[target]]\nkind = "tau_hwa"\nvalue = 0.95\n'
    )
    for name, call in {
        "calibrate": lambda: sf.calibrate(spec),
        "feel map": lambda: sf.feel("weave", map=True, map_latency=[0, 20], map_speed=[30, 60, 100, 150]),
    }.items():
        late = seconds_to_interrupt(call)
        assert late < WITHIN, f"{name}: KeyboardInterrupt {late:.2f} s after the signal"
        time.sleep(6.0)  # let the dropped run end
