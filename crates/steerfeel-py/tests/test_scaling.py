"""The scaling coefficient from Python: one set, a batch of Eq. 5.3 ratio sets (rayon inside,
the GIL released), designs run whole or by shard and merged into the command line's points.csv."""

import pickle
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import steerfeel as sf
from steerfeel.scaling import Design, run_shard, run_sharded

# A cheap, stable search setting for tests that compare numbers, not accuracy: RK4 at 0.2 ms.
FAST = dict(dt=2e-4)


def test_one_set_is_the_paper_point_and_a_batch_row_of_ones_is_that_set():
    one = sf.scaling_coefficient(**FAST)
    # The paper's s_EPS2HWA is 0.7282; steerfeel's search finds 0.725 on the default set (the
    # README's section on the scaling coefficient explains the difference).
    assert one["scaling_coefficient"] == pytest.approx(0.725, abs=2e-3)
    assert one["criterion_met"] and one["amplitude"] == pytest.approx(4.5 * one["scaling_coefficient"])
    batch = sf.scaling_coefficients(np.ones((1, 9)), **FAST)
    for key in ("amplitude", "mean_relative_error_pct", "tau_hwa", "hwa_runs"):
        assert batch[key][0] == one[key], key
    assert batch["s"][0] == one["scaling_coefficient"]


def test_each_batch_row_is_the_set_with_its_ratios_applied():
    # The base set, then the HWA motor damping c_em x1.5 and x0.7 (a motor inertia x1.2 too).
    rows = np.array([[1.0] * 9, [1.2] + [1.0] * 5 + [1.5, 1.0, 1.0], [1.0] * 6 + [0.7, 1.0, 1.0]])
    batch = sf.scaling_coefficients(rows, **FAST)
    assert list(batch)[:11] == ["index", "block", *sf.RATIOS]
    base = sf.Parameters()
    for i, row in enumerate(rows):
        p = base.copy()
        for symbol, ratio in zip(sf.RATIOS, row):
            f = next(f for f in sf.scaling.factors() if f["symbol"] == symbol)
            if ratio != 1.0:
                p[f["path"]] = ratio * base[f["path"].replace("hwa.", "eps.", 1)]
        assert batch["s"][i] == sf.scaling_coefficient(p, **FAST)["scaling_coefficient"], i
    # The settled angle of a free system is the pulse's impulse over its total damping, in which
    # the motor's counts with the worm ratio squared: a more damped HWA motor needs a larger
    # pulse, a less damped one a smaller (the README's scaling section: c_em dominates s*).
    assert batch["s"][1] > batch["s"][0] > batch["s"][2]
    # Named factors, T_max among them.
    tm = sf.scaling_coefficients([[1.0, 2.0]], factors=["J_em", "T_max"], **FAST)
    assert list(tm)[2:4] == ["J_em", "T_max"] and tm["ok"][0]


def test_bad_batches_raise_steerfeel_error():
    with pytest.raises(sf.SteerfeelError, match=r"expected a 2-D array of shape \(n, 9\), got shape \[2, 3\]"):
        sf.scaling_coefficients(np.ones((2, 3)))
    with pytest.raises(sf.SteerfeelError, match="a factor value > 0"):
        sf.scaling_coefficients([[1.0] * 8 + [float("nan")]])
    with pytest.raises(sf.SteerfeelError, match="a factor value > 0"):
        sf.scaling_coefficients([[1.0] * 8 + [-1.0]])
    with pytest.raises(sf.SteerfeelError, match="did you mean"):
        sf.scaling_coefficients([[1.0]], factors=["J_emm"])
    with pytest.raises(sf.SteerfeelError, match="threads = 0"):
        sf.scaling_coefficients(np.ones((1, 9)), threads=0)


def test_the_gil_is_released_while_a_batch_runs():
    ticks = []
    done = threading.Event()

    def batch():
        sf.scaling_coefficients(np.ones((16, 9)) * np.linspace(0.8, 1.2, 16)[:, None], threads=1, **FAST)
        done.set()

    start = time.perf_counter()
    worker = threading.Thread(target=batch)
    worker.start()
    # While the batch runs (16 searches, a third of a second or more), this thread keeps running
    # Python every 5 ms; it could not tick at all if the native code held the GIL.
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.005)
    worker.join()
    elapsed = time.perf_counter() - start
    expected = elapsed / 0.005
    assert len(ticks) >= 10 and len(ticks) >= 0.3 * expected, f"{len(ticks)} ticks in {elapsed:.2f} s"


def test_shards_merge_into_the_whole_studys_bytes_and_the_command_lines(run_cli, tmp_path):
    design = Design.sweep(factors=["J_em", "k_tb"], range=(0.5, 2.0), points=3)
    assert len(design) == 6 and design.blocks == ["J_em"] * 3 + ["k_tb"] * 3
    whole = design.run(**FAST)
    parts = [pickle.loads(pickle.dumps(run_shard(design, k, 3, **FAST))) for k in (3, 1, 2)]
    assert [len(p) for p in parts] == [2, 2, 2] and parts[0].shard == (3, 3)
    merged = pickle.loads(pickle.dumps(design)).merge(parts)
    assert merged.points_csv() == whole.points_csv()
    run_cli("--quiet", "scaling", "sweep", "--factors", "J_em,k_tb", "--range", "0.5,2", "--points", "3", "--dt", "2e-4", "--out", str(tmp_path / "cli"))
    assert merged.points_csv() == (tmp_path / "cli" / "points.csv").read_bytes()
    merged.write_points(tmp_path / "points.csv")
    assert (tmp_path / "points.csv").read_bytes() == whole.points_csv()
    table = merged.to_dict()
    np.testing.assert_array_equal(table["J_em"], design.values[:, 0])
    assert table["ok"].all() and table["s"][1] == table["s"][4]  # both base points are the base set


def test_run_sharded_submits_every_shard_to_an_executor_and_merges_them():
    design = Design.given(np.array([[1.0, 1.0], [1.2, 1.0], [1.0, 1.2], [0.8, 0.9], [1.1, 1.1]]), factors=["J_em", "c_em"])
    with ThreadPoolExecutor(max_workers=2) as pool:
        merged = run_sharded(pool, design, 3, threads=1, **FAST)
    assert merged.points_csv() == design.run(**FAST).points_csv()
    assert merged.shard == (1, 1) and len(merged) == 5
    with pytest.raises(ValueError, match="shards = 0"):
        run_sharded(ThreadPoolExecutor(), design, 0)


def test_merging_refuses_a_missing_a_repeated_or_a_foreign_shard():
    design = Design.given(np.array([[1.0, 1.0], [1.2, 1.0], [1.0, 1.2]]), factors=["J_em", "k_tb"])
    parts = [design.run(shard=(k, 2), **FAST) for k in (1, 2)]
    with pytest.raises(sf.SteerfeelError, match="missing: 2/2"):
        design.merge(parts[:1])
    with pytest.raises(sf.SteerfeelError, match="given twice"):
        design.merge([parts[0], parts[0], parts[1]])
    other = Design.given(np.array([[1.0, 1.0], [1.3, 1.0], [1.0, 1.2]]), factors=["J_em", "k_tb"])
    with pytest.raises(sf.SteerfeelError, match="not the study's point"):
        other.merge(parts)
    with pytest.raises(sf.SteerfeelError, match="K/N with 1 <= K <= N"):
        design.run(shard=(3, 2))


def test_designs_pickle_as_their_recipe():
    for design in (
        Design.saltelli(samples=4, seed=7),
        Design.sweep(points=2),
        Design.given([[1.0] * 9, [2.0] * 9]),
    ):
        copy = pickle.loads(pickle.dumps(design))
        assert (copy.kind, copy.factors, copy.ranges, copy.blocks) == (design.kind, design.factors, design.ranges, design.blocks)
        np.testing.assert_array_equal(copy.values, design.values)
    assert len(Design.saltelli(samples=4)) == 4 * (10 + 2)
    # The recipe's count and seed are None where the kind has none, not a stand-in 0.
    recipes = [d.__reduce__()[1][3:5] for d in (Design.saltelli(samples=4, seed=7), Design.sweep(points=2), Design.given([[1.0] * 9]))]
    assert recipes == [(4, 7), (2, None), (None, None)]


def test_bad_designs_raise_steerfeel_error():
    with pytest.raises(sf.SteerfeelError, match="at most 100000 values per factor"):
        Design.sweep(points=10**9)
    with pytest.raises(sf.SteerfeelError, match="2 to 65536 base samples"):
        Design.saltelli(samples=10**6)
    with pytest.raises(sf.SteerfeelError, match="LOWER < UPPER"):
        Design.saltelli(range=(2.0, 1.0))
    with pytest.raises(sf.SteerfeelError, match="is given twice"):
        Design.sweep(factors=["J_em", "motor_inertia"])
    with pytest.raises(sf.SteerfeelError, match=r"shape \(n, 9\)"):
        Design.given(np.ones(9))


def test_the_columns_keep_the_predicted_s_of_points_csv():
    design = Design.given(np.array([[1.0, 1.0], [1.5, 0.8]]), factors=["J_em", "c_em"])
    results = design.run(**FAST)
    table = results.to_dict()
    # points.csv writes s_predicted in shortest round-trip form: reading it back gives the bits.
    csv = np.genfromtxt(results.points_csv().splitlines(), delimiter=",", names=True, dtype=None, encoding="utf-8")
    np.testing.assert_array_equal(table["s_predicted"], csv["s_predicted"])
    assert list(table).index("s_predicted") == list(table).index("s") + 1
    # The prediction (reduced models and the fitted correction) is close to the searched s*:
    # within 5 % at these mild ratios (a bound well above the README's accuracy table).
    np.testing.assert_allclose(table["s_predicted"], table["s"], rtol=0.05)
    batch = sf.scaling_coefficients(np.array([[1.0, 1.0], [1.5, 0.8]]), factors=["J_em", "c_em"], **FAST)
    np.testing.assert_array_equal(batch["s_predicted"], table["s_predicted"])
