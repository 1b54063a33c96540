"""feel() from Python: steering feel, EPS against SBW, equal to `steerfeel feel --json` on every
key they share (the dict adds both cars' histories as NumPy arrays)."""

import json

import numpy as np
import pytest

import steerfeel as sf


def test_feel_is_the_command_lines_json(run_cli):
    cli = json.loads(run_cli("--quiet", "feel", "--manoeuvre", "weave", "--json"))
    py = sf.feel("weave")
    # Every key of the command line's JSON, where the inputs came from included; the dict adds
    # the histories and the figures' SI units.
    assert set(py) - set(cli) == {"eps_history", "sbw_history", "units"}
    assert set(cli) - set(py) == set()
    assert py["parameter_file"] == "<embedded params/paper.toml>"
    assert py["car_file"] == "<embedded params/car.toml>"
    assert py["latency_sweep"] is None
    for key in set(cli) & set(py):
        # serde_json prints shortest round-trip numbers on both sides, so equal floats compare equal.
        assert py[key] == cli[key], key
    assert py["stability"]["stable"] is True


def test_the_sbw_car_feels_as_the_eps_car_and_its_histories_are_arrays():
    py = sf.feel("weave")
    for name, pct in py["difference_pct"].items():
        if pct is not None:
            assert abs(pct) <= 10.0, (name, pct)
    eps, sbw = py["eps_history"], py["sbw_history"]
    assert isinstance(eps["t"], np.ndarray) and eps["t"].shape == sbw["t"].shape
    # The weave's lateral acceleration reaches about 1.2 m/s^2 on the default sets (the rack's
    # and the torsion bar's compliance take some of the closed form's 2 m/s^2).
    assert 1.0 < np.max(np.abs(eps["lateral_acceleration"])) < 2.0
    assert "rack_target" in sbw and "rack_target" not in eps


def test_a_latency_list_runs_a_sweep_and_reports_an_unstable_point():
    # The predictor (the default) holds at any latency; the emulation, which closes its loop
    # through the bus, loses stability by 20 ms on the default car.
    assert all(p["stability"]["stable"] for p in sf.feel("weave", latency=[0, 20])["latency_sweep"])
    py = sf.feel("weave", strategy="emulation", latency=[0, 20])
    points = py["latency_sweep"]
    assert [p["latency"] for p in points] == [0.0, 0.02]
    assert points[0]["stability"]["stable"] is True
    assert points[1]["stability"]["stable"] is False
    assert points[1]["sbw"] is None and "exceeds" in points[1]["stability"]["reason"]


def test_bad_feel_input_raises_with_the_message():
    with pytest.raises(sf.SteerfeelError, match="manoeuvre"):
        sf.feel("zigzag")
    with pytest.raises(sf.SteerfeelError, match="rack-force"):
        sf.feel("weave", strategy="magic")
    with pytest.raises(sf.SteerfeelError, match="whole number of controller periods"):
        sf.feel("weave", latency=0.3)


def test_feel_names_the_files_it_read_as_the_command_line(run_cli, tmp_path):
    car = tmp_path / "car.toml"
    car.write_text(run_cli("params", "--car"))
    params = tmp_path / "paper.toml"
    params.write_text(sf.Parameters().to_toml())
    cli = json.loads(run_cli("--quiet", "feel", "--manoeuvre", "transition", "--json", "--car", str(car), "--params", str(params)))
    py = sf.feel("transition", car=car, params=params)
    assert set(cli) - set(py) == set()
    for key in set(cli) & set(py):
        assert py[key] == cli[key], key
    assert py["car_file"] == str(car) and py["parameter_file"] == str(params)
    # A set built in Python has no file: it is named as such.
    assert sf.feel("transition", params=sf.Parameters())["parameter_file"] == "<steerfeel.Parameters>"


def test_every_figure_and_history_column_has_its_si_unit():
    for manoeuvre in ("weave", "transition"):
        py = sf.feel(manoeuvre)
        assert set(py["units"]) == set(py["eps"]) == set(py["sbw"]), manoeuvre
        for h in ("eps_history", "sbw_history"):
            assert set(py[h].units) == set(py[h]) and all(py[h].units.values()), (manoeuvre, h)
    weave = sf.feel("weave")
    assert weave["units"]["torque_gradient_0g"] == "N m/(m/s^2)"
    assert weave["units"]["angle_hysteresis"] == "rad" and weave["units"]["peak_steering_wheel_torque"] == "N m"
    # The field's units are the SI ones times their factor (angle_hysteresis: deg = rad x 180/pi).
    f = weave["field_units"]["angle_hysteresis"]
    assert f["unit"] == "deg" and f["eps"] == weave["eps"]["angle_hysteresis"] * f["factor"]
    assert weave["sbw_history"].units["rack_force_estimate"] == "N"
    assert weave["eps_history"].units["lateral_acceleration"] == "m/s^2"


def assert_same_as_cli(py, cli):
    assert set(py) - set(cli) == {"eps_history", "sbw_history", "units"}
    assert set(cli) - set(py) == set()
    for key in cli:
        assert py[key] == cli[key], key


def test_speed_is_the_command_lines_speed_option(run_cli):
    cli = json.loads(run_cli("--quiet", "feel", "--manoeuvre", "weave", "--speed", "80", "--json"))
    py = sf.feel("weave", speed=80)
    assert_same_as_cli(py, cli)
    # The speed is reported in m/s (80 km/h / 3.6), and it changes the figures.
    assert py["speed"] == pytest.approx(80 / 3.6, rel=1e-15)
    assert py["eps"] != sf.feel("weave")["eps"]


def test_stability_adds_the_command_lines_stability_analysis(run_cli):
    cli = json.loads(run_cli("--quiet", "feel", "--manoeuvre", "weave", "--stability", "--latency", "0,10,20", "--json"))
    py = sf.feel("weave", stability=True, latency=[0, 10, 20])
    assert_same_as_cli(py, cli)
    analysis = {s["strategy"]: s for s in py["stability_analysis"]}
    # The predictor has no delay margin within the list; the emulation loses stability at
    # 20 ms (the sweep's simulated margin, as the latency sweep test above finds).
    assert analysis["predictor"]["margin"] is None
    assert analysis["emulation"]["simulated"] == 0.02
    assert "stability_analysis" not in sf.feel("weave", latency=[0, 10])


def test_map_adds_the_command_lines_stability_map(run_cli):
    cli = json.loads(
        run_cli("--quiet", "feel", "--manoeuvre", "weave", "--map", "--latency", "0,20", "--map-loss", "0,0.2",
                "--map-speed", "60,100", "--json")
    )
    py = sf.feel("weave", map=True, latency=[0, 20], map_loss=[0, 0.2], map_speed=[60, 100])
    assert_same_as_cli(py, cli)
    cells = py["stability_map"]["cells"]
    assert len(cells) == 2 * 2 * 2
    assert {c["speed"] for c in cells} == {60 / 3.6, 100 / 3.6}
    # map_latency= gives the map's latencies without a sweep: the same cells, no latency_sweep.
    alone = sf.feel("weave", map=True, map_latency=[0, 20], map_loss=[0, 0.2], map_speed=[60, 100])
    assert alone["stability_map"] == py["stability_map"] and alone["latency_sweep"] is None


def test_the_stability_analysis_and_map_are_refused_as_on_the_command_line():
    with pytest.raises(sf.SteerfeelError, match='expected manoeuvre="weave"'):
        sf.feel("transition", stability=True)
    with pytest.raises(sf.SteerfeelError, match='expected manoeuvre="weave"'):
        sf.feel("parking", map=True)
    with pytest.raises(sf.SteerfeelError, match="map: "):
        sf.feel("weave", map=True, map_loss=[0.2, 0.1])
    with pytest.raises(sf.SteerfeelError, match="map: "):
        sf.feel("weave", map=True, map_speed=[-30])
    with pytest.raises(sf.SteerfeelError, match="expected increasing latencies"):
        sf.feel("weave", latency=[20, 10])


def test_an_oversized_feel_run_is_refused_before_it_starts():
    # The weave's 20 s at an RK4 step of 1e-9 s: 2e10 steps, over the library's 1e9 (minutes of
    # work): refused at once, as `steerfeel feel --solver rk4 --dt 1e-9` refuses it.
    import time

    start = time.monotonic()
    with pytest.raises(sf.SteerfeelError, match="steps"):
        sf.feel("weave", solver="rk4", dt=1e-9)
    assert time.monotonic() - start < 5.0
