"""Shared fixtures: the roadprof CLI (build/bin/roadprof, or $ROADPROF_CLI),
a runner that calls it into a temporary folder, and a reader of the CSV
files it writes (so that a test compares the module's arrays with the
command's output to the last bit: both write and read shortest round-trip
decimals)."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "data"


@pytest.fixture(scope="session")
def cli():
    path = pathlib.Path(os.environ.get("ROADPROF_CLI", REPO / "build" / "bin" / "roadprof"))
    if not path.exists():
        pytest.skip(f"the roadprof CLI is not built ({path})")
    return path


class Cli:
    def __init__(self, path, folder):
        self.path = path
        self.folder = pathlib.Path(folder)

    def __call__(self, *args, ok=True):
        """Runs `roadprof ARGS` in the folder; returns the completed process."""
        p = subprocess.run([str(self.path), *map(str, args)], cwd=self.folder,
                           capture_output=True, text=True)
        if ok:
            assert p.returncode == 0, f"roadprof {' '.join(map(str, args))}:\n{p.stderr}"
        return p

    def error(self, *args):
        """The one-line message of a refused command (exit 2), without 'roadprof ...: error: '."""
        p = self(*args, ok=False)
        assert p.returncode == 2, p.stderr
        line = [l for l in p.stderr.splitlines() if l.strip()][0]
        return line.split("error: ", 1)[1] if "error: " in line else line

    def file(self, name):
        return self.folder / name


def read_csv(path):
    """A roadprof CSV: '#' comment lines, a header, numbers; a dict of columns."""
    lines = [l for l in pathlib.Path(path).read_text().splitlines() if not l.startswith("#")]
    names = lines[0].split(",")
    data = np.array([[float(c) for c in l.split(",")] for l in lines[1:] if l], dtype=float)
    data = data.reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}


@pytest.fixture
def run_cli(cli, tmp_path):
    return Cli(cli, tmp_path)


@pytest.fixture(scope="session")
def session_cli(cli, tmp_path_factory):
    return Cli(cli, tmp_path_factory.mktemp("cli"))


# The road and run most tests share, made once by the CLI: 300 m of class D
# at 20 m/s (about 3000 samples at 200 Hz).
ROAD_ARGS = dict(iso_class="D", length_m=300, spacing_m=0.05, band=(0.01, 10), seed=5)


@pytest.fixture(scope="session")
def cli_run(session_cli):
    c = session_cli
    c("road", "--class", "D", "--length", 300, "--spacing", 0.05, "--band", "0.01,10",
      "--seed", 5, "--out", "road.csv")
    c("simulate", "--road", "road.csv", "--speed", 20, "--rate", 200, "--seed", 1,
      "--out", "run.csv")
    return c
