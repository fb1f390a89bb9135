"""Shared fixtures: the repository's paths and the built ``tether-opt`` CLI, whose JSON the
package must reproduce exactly."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
from typing import Any, List

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
CONFIGS = ROOT / "configs"


def _find_cli() -> pathlib.Path:
    env = os.environ.get("TETHER_OPT_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "tether-opt"
        if p.is_file():
            return p
    subprocess.run(
        ["cargo", "build", "--quiet", "--bin", "tether-opt"], cwd=ROOT, check=True
    )
    return ROOT / "target" / "debug" / "tether-opt"


class Cli:
    """Runs the CLI and reads its JSON output."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path = path

    def run(self, args: List[str], stdin: bytes | None = None) -> "subprocess.CompletedProcess[bytes]":
        return subprocess.run(
            [str(self.path), *args], input=stdin, capture_output=True, cwd=ROOT
        )

    def json(self, args: List[str], stdin: bytes | None = None) -> Any:
        r = self.run(args, stdin)
        assert r.stdout, f"no output from {args}: {r.stderr.decode()}"
        return json.loads(r.stdout)


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(_find_cli())


@pytest.fixture(scope="session")
def configs() -> pathlib.Path:
    return CONFIGS
