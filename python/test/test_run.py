"""Vehicles and runs: simulate against `roadprof simulate`, runs from
arrays and DataFrames, and their errors."""
import numpy as np
import pytest

import roadprof as rp
from conftest import DATA, ROAD_ARGS, read_csv


def test_load_vehicle():
    jeep = rp.load_vehicle()
    assert jeep.source == "built-in" and jeep.wheelbase_m == 2.28
    other = rp.load_vehicle(str(DATA / "vehicles" / "jeep.toml"))
    assert other.name == jeep.name


def test_load_vehicle_error_is_the_clis(run_cli):
    bad = run_cli.file("bad.toml")
    bad.write_text((DATA / "vehicles" / "jeep.toml").read_text().replace(
        "wheelbase_m = 2.28", "wheelbase_m = -2"))
    run_cli("road", "--class", "C", "--length", 100, "--out", "r.csv")
    message = run_cli.error("simulate", "--road", "r.csv", "--vehicle", bad, "--out", "o.csv")
    with pytest.raises(ValueError) as e:
        rp.load_vehicle(str(bad))
    assert str(e.value) == message
    assert str(bad) in message


def test_simulate_equals_the_cli(cli_run):
    road = rp.synthesize_road(**ROAD_ARGS)
    run = rp.simulate(road, rp.load_vehicle(), speed_m_per_s=20, rate_hz=200, seed=1)
    want = read_csv(cli_run.file("run.csv"))
    assert run.names == list(want)
    for name, column in want.items():
        assert np.array_equal(run[name], column), name
    assert run.rate_hz == pytest.approx(200)
    assert any(c.startswith("road identity") for c in run.comments)


def test_simulate_with_noise_and_a_speed_profile_equals_the_cli(run_cli):
    run_cli("road", "--class", "C", "--length", 200, "--seed", 3, "--out", "r.csv")
    profile = run_cli.file("speed.csv")
    profile.write_text("x_m,speed_m_per_s\n0,10\n100,20\n200,15\n")
    run_cli("simulate", "--road", "r.csv", "--speed", profile, "--noise-rms", 0.05, "--seed", 4,
            "--out", "run.csv")
    road = rp.synthesize_road("C", length_m=200, seed=3)
    run = rp.simulate(road, speed_m_per_s=([0, 100, 200], [10, 20, 15]), noise_rms_m_per_s2=0.05,
                      seed=4)
    want = read_csv(run_cli.file("run.csv"))
    for name, column in want.items():
        assert np.array_equal(run[name], column), name


def test_simulate_errors():
    road = rp.synthesize_road("C", length_m=100)
    with pytest.raises(ValueError, match="field 'rate_hz'"):
        rp.simulate(road, rate_hz=-5)
    with pytest.raises(ValueError, match="field 'speed_m_per_s'"):
        rp.simulate(road, speed_m_per_s=500)
    with pytest.raises(ValueError, match="speed_m_per_s"):
        rp.simulate(road, speed_m_per_s=([0, 100], [10, -1]))


def test_run_from_columns_and_back(tmp_path):
    road = rp.synthesize_road("C", length_m=100)
    run = rp.simulate(road, duration_s=2)
    again = rp.Run(run.columns, source="copy")
    assert again.names == run.names and np.array_equal(again["acc_fl"], run["acc_fl"])
    run.write_csv(str(tmp_path / "run.csv"))
    back = rp.read_run(str(tmp_path / "run.csv"))
    for name in run.names:
        assert np.array_equal(back[name], run[name])


def test_run_from_columns_is_checked_as_a_run_file():
    road = rp.synthesize_road("C", length_m=100)
    cols = rp.simulate(road, duration_s=2).columns
    missing = dict(cols)
    del missing["acc_roll"]
    with pytest.raises(ValueError, match="Run: .*acc_roll"):
        rp.Run(missing)
    uneven = dict(cols)
    uneven["t_s"] = uneven["t_s"].copy()
    uneven["t_s"][5] += 1e-3
    with pytest.raises(ValueError, match="field 't_s': uneven spacing"):
        rp.Run(uneven)
    short = dict(cols)
    short["acc_fl"] = short["acc_fl"][:-1]
    with pytest.raises(ValueError, match="field 'acc_fl'"):
        rp.Run(short)


def test_read_run_error_is_the_clis(cli_run, run_cli):
    lines = cli_run.file("run.csv").read_text().splitlines(keepends=True)
    header = next(i for i, l in enumerate(lines) if not l.startswith("#"))
    cells = lines[header + 3].split(",")
    cells[4] = "abc"
    lines[header + 3] = ",".join(cells)
    bad = run_cli.file("bad_run.csv")
    bad.write_text("".join(lines))
    message = run_cli.error("estimate", "--method", "kalman", "--data", bad, "--out", "e.csv")
    with pytest.raises(ValueError) as e:
        rp.read_run(str(bad))
    assert str(e.value) == message
    assert f"{bad}:{header + 4}:" in message


def test_run_pandas_round_trip():
    pd = pytest.importorskip("pandas")
    road = rp.synthesize_road("C", length_m=100)
    run = rp.simulate(road, duration_s=2)
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == run.names
    back = rp.Run.from_pandas(df)
    assert np.array_equal(back["acc_bounce"], run["acc_bounce"])
