"""Shared fixtures: the repository's bundled data and the `spanwind` command line (built by
`cargo build --release` if it is not there yet), so that Python results can be compared with
the CLI's on the same inputs."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "data"


def _cli() -> pathlib.Path:
    env = os.environ.get("SPANWIND_BIN")
    if env:
        return pathlib.Path(env)
    exe = REPO / "target" / "release" / "spanwind"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "spanwind"], cwd=REPO, check=True
        )
    return exe


@pytest.fixture(scope="session")
def cli():
    exe = _cli()

    def run(*args, check=True):
        p = subprocess.run(
            [str(exe), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if check and p.returncode != 0:
            raise AssertionError(f"spanwind {' '.join(map(str, args))}: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def data():
    return DATA
