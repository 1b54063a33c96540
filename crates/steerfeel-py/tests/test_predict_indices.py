"""scaling_predict() and Design.indices() from Python: equal to `steerfeel scaling predict --json`
and `steerfeel scaling indices DIR --json` on every key they share (both sides print the
library's one JSON builder; serde_json's shortest round-trip numbers make equal floats compare
equal, so the comparisons are exact)."""

import json

import numpy as np
import pytest

import steerfeel as sf
from steerfeel.scaling import Design

# The design's cheap search setting: RK4 at 0.2 ms (the numbers are compared, not their accuracy).
FAST = dict(dt=2e-4)


def test_scaling_predict_is_the_command_lines_json(run_cli, tmp_path):
    cli = json.loads(run_cli("scaling", "predict", "--json"))
    py = sf.scaling_predict()
    assert py == cli
    # The default set's prediction is its searched s* (0.7251) within the README's 0.5 %.
    assert py["predicted"] == pytest.approx(0.7251, rel=5e-3)
    assert set(py["ratios"]) == set(sf.RATIOS) and py["in_fit_range"] is True
    # Another set, from a file: the HWA motor damping x1.5 moves every number that depends on it.
    p = sf.Parameters()
    p["hwa.motor.damping"] = 1.5 * p["eps.motor.damping"]
    path = tmp_path / "damped.toml"
    path.write_text(p.to_toml())
    cli = json.loads(run_cli("scaling", "predict", "--params", str(path), "--json"))
    assert sf.scaling_predict(path) == cli == sf.scaling_predict(p)
    assert cli["ratios"]["c_em"] == pytest.approx(1.5, rel=1e-12)
    assert cli["predicted"] > py["predicted"]


def test_verify_adds_the_searched_s_and_the_solver_as_the_command_line(run_cli):
    cli = json.loads(run_cli("--quiet", "scaling", "predict", "--verify", "--json"))
    py = sf.scaling_predict(verify=True)
    assert py == cli
    assert py["solver_choice"] == "dopri5" and py["solver_switch"] is None
    assert py["relative_difference"] == py["predicted"] / py["searched"] - 1.0
    cli = json.loads(run_cli("--quiet", "scaling", "predict", "--verify", "--solver", "auto", "--json"))
    assert sf.scaling_predict(verify=True, solver="auto") == cli
    assert cli["solver_choice"] == "auto"


def test_bad_prediction_input_raises_as_the_command_line_refuses_it():
    with pytest.raises(sf.SteerfeelError, match="apply to verify=True only"):
        sf.scaling_predict(dt=1e-4)
    with pytest.raises(sf.SteerfeelError, match="dt"):
        sf.scaling_predict(verify=True, solver="dopri5", dt=1e-4)
    with pytest.raises(FileNotFoundError):
        sf.scaling_predict("no-such-set.toml")


@pytest.fixture(scope="module")
def saltelli_study(run_cli, tmp_path_factory):
    """A small Saltelli design over J_em and c_em (8 base samples, 32 points), run by the
    command line into a folder and by Python."""
    out = tmp_path_factory.mktemp("design") / "cli"
    run_cli("--quiet", "scaling", "design", "--factors", "J_em,c_em", "--samples", "8", "--dt", "2e-4", "--out", str(out))
    design = Design.saltelli(factors=["J_em", "c_em"], samples=8)
    return out, design, design.run(**FAST)


def test_indices_are_the_command_lines_from_results_and_from_points_csv(run_cli, saltelli_study):
    out, design, results = saltelli_study
    assert results.points_csv() == (out / "points.csv").read_bytes()
    cli = json.loads(run_cli("scaling", "indices", str(out), "--json"))
    assert design.indices(results) == cli
    assert design.indices(out / "points.csv") == cli
    assert design.indices(str(out / "points.csv")) == cli
    assert cli["samples"] == 8 and [f["factor"] for f in cli["factors"]] == ["J_em", "c_em"]
    for f in cli["factors"]:
        for index in ("first_order", "total"):
            e = f[index]
            assert e["low"] <= e["high"] and e["conf"] >= 0.0, (f["factor"], index)
    # The motor damping c_em dominates s* (the README's scaling section): its total index is
    # above J_em's on any design that samples both over [0.25, 4].
    total = {f["factor"]: f["total"]["value"] for f in cli["factors"]}
    assert total["c_em"] > total["J_em"]


def test_the_bootstrap_keywords_are_the_command_lines_options(run_cli, saltelli_study, tmp_path):
    out, design, results = saltelli_study
    cli = json.loads(
        run_cli("scaling", "indices", str(out), "--out", str(tmp_path / "again"), "--resamples", "50",
                "--confidence", "0.9", "--bootstrap-seed", "3", "--json")
    )
    py = design.indices(results, resamples=50, confidence=0.9, bootstrap_seed=3)
    assert py == cli
    assert (py["resamples"], py["confidence"], py["bootstrap_seed"]) == (50, 0.9, 3)
    assert py != design.indices(results)


def test_indices_refuse_a_shard_other_points_or_a_design_without_saltellis_layout(saltelli_study, tmp_path):
    out, design, results = saltelli_study
    with pytest.raises(sf.SteerfeelError, match="merge the shards first"):
        design.indices(design.run(shard=(1, 2), **FAST))
    other = Design.saltelli(factors=["J_em", "c_em"], samples=8, seed=5)
    with pytest.raises(sf.SteerfeelError, match="not the study's point"):
        other.indices(results)
    with pytest.raises(sf.SteerfeelError, match="Saltelli's design"):
        Design.given(np.ones((2, 2)), factors=["J_em", "c_em"]).indices(results)
    with pytest.raises(sf.SteerfeelError, match="resamples"):
        design.indices(results, resamples=1)
    with pytest.raises(FileNotFoundError):
        design.indices(tmp_path / "points.csv")
    with pytest.raises(sf.SteerfeelError, match="StudyResults or the path"):
        design.indices(42)
