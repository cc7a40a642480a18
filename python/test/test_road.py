"""Roads: synthesis and measured roads against `roadprof road`, and their errors."""
import numpy as np
import pytest

import roadprof as rp
from conftest import DATA, ROAD_ARGS, read_csv


def test_synthesize_road_equals_the_cli(cli_run):
    road = rp.synthesize_road(**ROAD_ARGS)
    want = read_csv(cli_run.file("road.csv"))
    assert len(road) == len(want["x_m"]) == 6001
    assert np.array_equal(road.x_m, want["x_m"])
    assert np.array_equal(road.left_m, want["left_m"])
    assert np.array_equal(road.right_m, want["right_m"])
    assert road.spacing_m == 0.05 and road.x0_m == 0.0


def test_synthesize_road_by_gd_and_one_track(run_cli):
    run_cli("road", "--gd-n0", 300, "--length", 200, "--tracks", 1, "--amplitudes", "fixed",
            "--seed", 9, "--out", "r.csv")
    road = rp.synthesize_road(gd_n0_m3=300e-6, length_m=200, tracks=1, amplitudes="fixed", seed=9)
    want = read_csv(run_cli.file("r.csv"))
    assert np.array_equal(road.left_m, want["left_m"])
    assert np.array_equal(road.left_m, road.right_m)


def test_read_road_equals_road_from(run_cli):
    src = DATA / "profile_1.txt"
    run_cli("road", "--from", src, "--spacing", 0.1, "--detrend", "linear", "--out", "m.csv")
    road = rp.read_road(str(src), spacing_m=0.1, detrend="linear")
    want = read_csv(run_cli.file("m.csv"))
    assert np.array_equal(road.x_m, want["x_m"])
    assert np.array_equal(road.left_m, want["left_m"])
    assert np.array_equal(road.right_m, want["right_m"])


def test_read_road_opencrg(run_cli):
    src = DATA / "roads" / "handmade_straight.crg"
    run_cli("road", "--from", src, "--offsets", "0.5,-0.5", "--out", "c.csv")
    road = rp.read_road(str(src), offsets=(0.5, -0.5))
    want = read_csv(run_cli.file("c.csv"))
    assert np.array_equal(road.left_m, want["left_m"])
    assert np.array_equal(road.right_m, want["right_m"])


def test_road_round_trip_through_its_csv(tmp_path):
    road = rp.synthesize_road(iso_class="C", length_m=100, seed=2)
    road.write_csv(str(tmp_path / "r.csv"))
    back = rp.read_road(str(tmp_path / "r.csv"))
    assert np.array_equal(back.left_m, road.left_m)


def test_synthesis_errors_name_the_argument():
    with pytest.raises(ValueError, match="field 'iso_class': give iso_class A..H or gd_n0_m3"):
        rp.synthesize_road(length_m=100)
    with pytest.raises(ValueError, match="field 'iso_class'"):
        rp.synthesize_road("Z")
    with pytest.raises(ValueError, match="field 'band': n_max exceeds the Nyquist"):
        rp.synthesize_road("C", spacing_m=0.5, band=(0.01, 10))
    with pytest.raises(ValueError, match="field 'amplitudes'"):
        rp.synthesize_road("C", amplitudes="loud")


def test_read_road_error_is_the_clis(run_cli):
    bad = run_cli.file("bad.txt")
    bad.write_text("0 0.001\n0.25 0.002\n0.5 abc\n0.75 0.001\n")
    message = run_cli.error("road", "--from", bad, "--out", "o.csv")
    with pytest.raises(ValueError) as e:
        rp.read_road(str(bad))
    assert str(e.value) == message
    assert f"{bad}:3" in message


def test_road_from_arrays_is_checked():
    r = rp.Road(np.zeros(10), spacing_m=0.1, x0_m=5.0)
    assert r.x_m[0] == 5.0 and r.length_m == pytest.approx(0.9)
    with pytest.raises(ValueError, match="field 'left_m'"):
        rp.Road([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="field 'right_m'"):
        rp.Road(np.zeros(10), np.zeros(9))
    with pytest.raises(ValueError):
        rp.Road(np.full(10, 2e4))  # above the road height limit
