"""Shared fixtures: the repository root and the `omaco` command the results are compared with."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> str:
    """The omaco binary: $OMACO_CLI, else target/debug/omaco built here by cargo."""
    given = os.environ.get("OMACO_CLI")
    if given:
        assert os.access(given, os.X_OK), f"OMACO_CLI={given} is not an executable"
        return given
    subprocess.run(["cargo", "build", "-q", "-p", "omaco-cli"], cwd=ROOT, check=True)
    path = ROOT / "target" / "debug" / "omaco"
    assert path.exists(), f"{path} was not built"
    return str(path)


def run_cli(cli: str, *args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([cli, *args], cwd=cwd, capture_output=True, text=True)
