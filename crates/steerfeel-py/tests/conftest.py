"""Shared fixtures of the steerfeel Python tests: the `steerfeel` command-line program (the
release binary the comparisons run), and a helper to run it."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


def _find_binary() -> Path:
    """The release `steerfeel` binary: $STEERFEEL_BIN, else the cargo target folders."""
    given = os.environ.get("STEERFEEL_BIN")
    if given:
        path = Path(given)
        if not path.is_file():
            pytest.fail(f"STEERFEEL_BIN={given}: no such file")
        return path
    candidates = []
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "steerfeel")
    candidates.append(REPO / "target" / "release" / "steerfeel")
    for path in candidates:
        if path.is_file():
            return path
    found = shutil.which("steerfeel")
    if found:
        return Path(found)
    pytest.fail(
        "the steerfeel binary was not found (looked in "
        + ", ".join(str(c) for c in candidates)
        + "): build it with `cargo build --release -p steerfeel-cli` or set STEERFEEL_BIN"
    )


@pytest.fixture(scope="session")
def steerfeel_bin() -> Path:
    return _find_binary()


@pytest.fixture(scope="session")
def run_cli(steerfeel_bin):
    """Runs `steerfeel ARGS...`; returns its stdout (fails the test on a non-zero exit)."""

    def run(*args: str) -> str:
        done = subprocess.run(
            [str(steerfeel_bin), *args], capture_output=True, text=True, check=False
        )
        if done.returncode != 0:
            pytest.fail(f"steerfeel {' '.join(args)} exited {done.returncode}: {done.stderr}")
        return done.stdout

    return run
