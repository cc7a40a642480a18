"""Profile analysis: IRI, Welch PSD and ISO class against `roadprof iri`,
`psd` and `classify`, and their errors."""
import json

import numpy as np
import pytest

import roadprof as rp
from conftest import DATA, read_csv

PROFILE = DATA / "profile_1.txt"


def profile():
    xz = np.loadtxt(PROFILE, comments="#")
    return xz[:, 0], xz[:, 1]


def test_iri_equals_the_cli_on_a_measured_profile(run_cli):
    run_cli("iri", "--in", PROFILE, "--out", "iri.csv")
    x, z = profile()
    got = rp.iri(x, z, segment_m=100)
    want = read_csv(run_cli.file("iri.csv"))
    for k in ("start_m", "end_m", "iri_m_per_km"):
        assert np.array_equal(got[k], want[k]), k
    # DESIGN.md: the reference implementation's 3.30, 2.44, 3.55, 4.09, 2.71 m/km.
    assert got["iri_m_per_km"][:5] == pytest.approx([3.30, 2.44, 3.55, 4.09, 2.71], rel=0.02)


def test_iri_exact_overlapping_and_uneven_equal_the_cli(run_cli):
    x, z = profile()
    run_cli("iri", "--in", PROFILE, "--method", "exact", "--segment", 50, "--step", 25,
            "--start", 490, "--out", "e.csv")
    got = rp.iri(x, z, 50, method="exact", step_m=25, start_m=490)
    want = read_csv(run_cli.file("e.csv"))
    assert np.array_equal(got["iri_m_per_km"], want["iri_m_per_km"])
    # Uneven positions: the exact piecewise-linear method in both.
    xu = x + 0.3 * 0.25 * np.sin(1e3 * np.arange(len(x)))
    xu[0], xu[-1] = x[0], x[-1]
    path = run_cli.file("uneven.txt")
    path.write_text("".join(f"{a!r} {b!r}\n" for a, b in zip(xu, z)))
    run_cli("iri", "--in", path, "--out", "u.csv")
    got = rp.iri(xu, z)
    want = read_csv(run_cli.file("u.csv"))
    assert np.array_equal(got["iri_m_per_km"], want["iri_m_per_km"])
    with pytest.raises(ValueError, match="uneven spacing"):
        rp.iri(xu, z, method="astm")


def test_iri_errors():
    x, z = profile()
    with pytest.raises(ValueError, match="field 'segment_m': must be positive"):
        rp.iri(x, z, segment_m=-1)
    with pytest.raises(ValueError, match="field 'method': expected auto, astm or exact"):
        rp.iri(x, z, method="fast")
    with pytest.raises(ValueError, match="field 'z_m'"):
        rp.iri(x, z[:-1])
    with pytest.raises(ValueError, match="field 'x_m'"):
        rp.iri(x[::-1], z)


def test_welch_psd_equals_the_cli(run_cli):
    run_cli("psd", "--in", PROFILE, "--out", "psd.csv")
    x, z = profile()
    f, g = rp.welch_psd(x, z)
    want = read_csv(run_cli.file("psd.csv"))
    assert np.array_equal(f, want["n_cpm"])
    assert np.array_equal(g, want["psd_z"])
    run_cli("psd", "--in", PROFILE, "--segment", 256, "--window", "hamming", "--overlap", 0.25,
            "--detrend", "linear", "--out", "psd2.csv")
    f, g = rp.welch_psd(x, z, segment=256, window="hamming", overlap=0.25, detrend="linear")
    assert np.array_equal(g, read_csv(run_cli.file("psd2.csv"))["psd_z"])


def test_welch_psd_of_a_time_series(cli_run):
    run = read_csv(cli_run.file("run.csv"))
    cli_run("psd", "--in", "run.csv", "--axis", "t_s", "--column", "acc_bounce",
            "--out", "psd_t.csv")
    f, g = rp.welch_psd(run["t_s"], run["acc_bounce"], axis="t_s")
    want = read_csv(cli_run.file("psd_t.csv"))
    assert np.array_equal(f, want["f_hz"])
    assert np.array_equal(g, want["psd_acc_bounce"])


def test_welch_psd_errors():
    x, z = profile()
    with pytest.raises(ValueError, match="field 'window'"):
        rp.welch_psd(x, z, window="square")
    with pytest.raises(ValueError, match="field 'segmnt'"):
        rp.welch_psd(x, z, segmnt=64)  # unknown keywords are refused, not ignored
    with pytest.raises(ValueError, match="uneven spacing"):
        rp.welch_psd(np.r_[x[:10], x[10:] + 0.1], z)


def test_classify_equals_the_cli(run_cli):
    run_cli("classify", "--in", PROFILE, "--json", "c.json")
    want = json.loads(run_cli.file("c.json").read_text())
    x, z = profile()
    got = rp.classify(x, z)
    assert got["fixed_waviness"] == want["fixed_waviness"]
    assert got["free_waviness"] == want["free_waviness"]
    assert got["class"] == want["fixed_waviness"]["class"]
    assert got["welch"] == want["welch"]
    assert got["spacing_m"] == want["spacing_m"]


def test_classify_errors():
    x, z = profile()
    with pytest.raises(ValueError, match="field 'band': NMAX is above the profile's Nyquist"):
        rp.classify(x, z, band=(0.1, 5))
