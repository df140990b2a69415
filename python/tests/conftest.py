"""Shared paths: the repository root, its examples and the CLI binary the results are compared
with (``WHIRL_BIN``, default ``target/release/whirl``, built by ``cargo test --workspace
--release`` before pytest runs in ``.ci/run``)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
CLI = pathlib.Path(os.environ.get("WHIRL_BIN", ROOT / "target" / "release" / "whirl"))


def cli(*args, cwd=None):
    """Runs the CLI; returns (exit code, stdout, stderr)."""
    if not CLI.exists():
        pytest.skip(f"the CLI binary {CLI} is not built (cargo build --release --bin whirl)")
    p = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args, cwd=None):
    """The CLI's one error line without its ``error: `` prefix (exit code 1 asserted)."""
    code, _, err = cli(*args, cwd=cwd)
    assert code == 1, f"expected exit code 1, got {code}: {err}"
    lines = [l for l in err.splitlines() if l.startswith("error: ")]
    assert len(lines) == 1, err
    return lines[0][len("error: "):]
