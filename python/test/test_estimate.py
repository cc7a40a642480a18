"""Estimators and scores: estimate_kalman, estimate (a NARX network) and
evaluate against `roadprof estimate` and `evaluate`, and their errors."""
import json

import numpy as np
import pytest

import roadprof as rp
from conftest import read_csv


@pytest.fixture(scope="module")
def run(cli_run):
    return rp.read_run(str(cli_run.file("run.csv")))


def assert_same_estimate(est, path):
    want = read_csv(path)
    assert np.array_equal(est.t_s, want["t_s"])
    assert np.array_equal(est.x_m, want["x_m"])
    for wheel in ("fl", "fr", "rl", "rr"):
        assert np.array_equal(getattr(est, "road_" + wheel), want["road_" + wheel]), wheel


def test_estimate_kalman_equals_the_cli(cli_run, run):
    cli_run("estimate", "--method", "kalman", "--data", "run.csv", "--out", "kalman.csv")
    est = rp.estimate_kalman(run, rp.load_vehicle())
    assert_same_estimate(est, cli_run.file("kalman.csv"))
    assert len(est) == len(run)


def test_estimate_kalman_options_equal_the_clis(cli_run, run):
    cli_run("estimate", "--method", "kalman", "--data", "run.csv", "--class", "D",
            "--noise-rms", "auto", "--high-cutoff", 2, "--out", "kalman2.csv")
    est = rp.estimate_kalman(run, iso_class="D", noise_rms_m_per_s2="auto", high_cutoff=2)
    assert_same_estimate(est, cli_run.file("kalman2.csv"))


def test_estimate_kalman_errors(run):
    with pytest.raises(ValueError, match="field 'iso_class'"):
        rp.estimate_kalman(run, iso_class="Q")
    with pytest.raises(ValueError, match="field 'noise_rms_m_per_s2'"):
        rp.estimate_kalman(run, noise_rms_m_per_s2=-1.0)
    with pytest.raises(ValueError, match="estimate_kalman: field 'hihg_cutoff'"):
        rp.estimate_kalman(run, hihg_cutoff=2)  # a misspelt option is refused


@pytest.fixture(scope="module")
def model(cli_run):
    # A small network, a few epochs: what is compared is the estimate it
    # gives, not how good it is.
    cli_run("train", "--data", "run.csv", "--hidden", 4, "--input-delays", "0:2",
            "--feedback-delays", "1:2", "--epochs", 3, "--quiet", "--out", "model.json")
    return cli_run.file("model.json")


def test_estimate_narx_equals_the_cli(cli_run, run, model):
    cli_run("estimate", "--model", model, "--data", "run.csv", "--out", "narx.csv")
    m = rp.load_model(str(model))
    assert m.kind == "narx" and m.sample_rate_hz == pytest.approx(200)
    est = rp.estimate(run, m)
    assert_same_estimate(est, cli_run.file("narx.csv"))
    cli_run("estimate", "--model", model, "--data", "run.csv", "--open-loop", "--out", "open.csv")
    est = rp.estimate(run, m, open_loop=True)
    assert est.open_loop
    assert_same_estimate(est, cli_run.file("open.csv"))


def test_estimate_narx_errors_are_the_clis(cli_run, run, model, run_cli):
    road = rp.synthesize_road("C", length_m=100)
    run100 = rp.simulate(road, rate_hz=100, duration_s=3)
    run100.write_csv(str(run_cli.file("run100.csv")))
    message = run_cli.error("estimate", "--model", model, "--data", run_cli.file("run100.csv"),
                            "--out", "e.csv")
    with pytest.raises(ValueError) as e:
        rp.estimate(rp.read_run(str(run_cli.file("run100.csv"))), rp.load_model(str(model)))
    assert str(e.value) == message
    assert "sample rate 100 Hz differs" in message
    with pytest.raises(ValueError, match="cannot open|No such file"):
        rp.load_model(str(run_cli.file("missing.json")))


def test_evaluate_equals_the_cli(cli_run, run):
    cli_run("estimate", "--method", "kalman", "--data", "run.csv", "--out", "k.csv")
    cli_run("evaluate", "--truth", "run.csv", "--estimate", "k.csv", "--skip-m", 20,
            "--json", "metrics.json")
    want = json.loads(cli_run.file("metrics.json").read_text())
    got = rp.evaluate(run, rp.estimate_kalman(run), skip_m=20)
    assert got["wheels"] == want["wheels"]
    assert got["mean"] == want["mean"]
    assert got["band_cycle_per_m"] == want["band_cycle_per_m"]
    assert got["mean"]["time_correlation"] > 0.5  # the smoother follows the road


def test_evaluate_refuses_another_runs_estimate(run):
    other = rp.simulate(rp.synthesize_road("D", length_m=300, seed=6), speed_m_per_s=20)
    with pytest.raises(ValueError, match="estimate was made from another run"):
        rp.evaluate(run, rp.estimate_kalman(other))
    with pytest.raises(ValueError, match="field 'band'"):
        rp.evaluate(run, rp.estimate_kalman(run), band=(1.0, 0.1))


def test_estimate_from_columns_and_pandas(run):
    est = rp.estimate_kalman(run)
    again = rp.Estimate(est.columns)
    assert np.array_equal(again.road_rl, est.road_rl)
    with pytest.warns(UserWarning, match="records no run identity"):
        scores = rp.evaluate(run, again)
    assert scores["mean"] == rp.evaluate(run, est)["mean"]
    pd = pytest.importorskip("pandas")
    df = est.to_pandas()
    assert list(df.columns) == ["t_s", "x_m", "road_fl", "road_fr", "road_rl", "road_rr"]
    assert np.array_equal(rp.Estimate.from_pandas(df).road_fr, est.road_fr)
    assert isinstance(df, pd.DataFrame)


def test_estimate_file_round_trip(run, tmp_path):
    est = rp.estimate_kalman(run)
    est.write_csv(str(tmp_path / "e.csv"))
    back = rp.read_estimate(str(tmp_path / "e.csv"))
    assert np.array_equal(back.road_m, est.road_m)
    assert rp.evaluate(run, back)["mean"] == rp.evaluate(run, est)["mean"]
