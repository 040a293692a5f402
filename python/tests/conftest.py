"""Fixtures: the octcd binary the Rust build made (for the comparisons with the command line)
and data it writes."""

import os
import pathlib
import shutil
import signal
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def default_sigint():
    """Restores SIGINT's default in a child before it runs: a shell that ignores SIGINT (a job
    in the background) passes the ignoring on, and the child would outlive a Ctrl-C (issue 30).
    Every process a test starts is started with it, and through subprocess.run or a
    communicate() whose failure kills it, so that none is left behind."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run(args, **kwargs):
    """subprocess.run of ``args`` with SIGINT's default in the child and a time limit (run
    kills the child when the limit passes or the test is interrupted)."""
    kwargs.setdefault("timeout", 600)
    return subprocess.run(args, preexec_fn=default_sigint, **kwargs)


def _binary() -> pathlib.Path:
    """The command line to compare with: $OCTCD_BIN, else the one `cargo test` built."""
    given = os.environ.get("OCTCD_BIN")
    if given:
        return pathlib.Path(given)
    for profile in ("release", "debug"):
        path = REPO / "target" / profile / "octcd"
        if path.exists():
            return path
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("no octcd binary and no cargo to build one")
    run([cargo, "build", "--quiet"], cwd=REPO, check=True)
    return REPO / "target" / "debug" / "octcd"


@pytest.fixture(scope="session")
def octcd_bin() -> pathlib.Path:
    return _binary()


@pytest.fixture(scope="session")
def cli(octcd_bin):
    """Runs the command line; returns its stdout (it must succeed)."""

    def octcd(*args: str) -> str:
        done = run([str(octcd_bin), *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, f"octcd {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    return octcd


@pytest.fixture(scope="session")
def data(tmp_path_factory, cli):
    """A 5-day record as CSV and as NetCDF, and a 2 x 3 region of 3 days, by `octcd synth`."""
    root = tmp_path_factory.mktemp("data")
    csv, nc, region = root / "five_days.csv", root / "five_days.nc", root / "region.nc"
    cli("synth", "--days", "5", "--out", csv)
    cli("synth", "--days", "5", "--out", nc)
    cli("synth", "--region", "--grid", "2x3", "--days", "3", "--out", region)
    return {"csv": csv, "nc": nc, "region": region, "root": root}
