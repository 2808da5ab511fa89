"""The `wgshade` command run as a user runs it, and what its one-line errors must look like."""

from __future__ import annotations

import os
import subprocess
import sys


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "wgshade", *args], capture_output=True,
                          text=True, env=env if env is not None else os.environ.copy(),
                          timeout=120)


def assert_one_line_error(result: subprocess.CompletedProcess[str], code: int, *words: str) -> None:
    assert result.returncode == code, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("wgshade: error:")
    for word in words:
        assert word in lines[0]
    assert "Traceback" not in result.stderr
