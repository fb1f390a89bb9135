"""The type stub `_core.pyi` agrees with the compiled module: mypy's stubtest imports
`tether_opt._core` and compares every name, signature and default with the stub."""

import os
import pathlib
import subprocess
import sys

import tether_opt

PACKAGE = pathlib.Path(tether_opt.__file__).parent


def _stubtest(**env):
    # mypy's cache lives in the environment's folder (target/py-venv), not in the sources.
    cache = pathlib.Path(sys.prefix) / "mypy-cache"
    return subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "--concise", "tether_opt._core"],
        capture_output=True,
        text=True,
        env={**os.environ, "MYPY_CACHE_DIR": str(cache), **env},
    )


def test_stub_matches_the_compiled_module():
    assert (PACKAGE / "_core.pyi").is_file() and (PACKAGE / "py.typed").is_file()
    r = _stubtest()
    assert r.returncode == 0, r.stdout + r.stderr


def test_stubtest_sees_a_wrong_stub(tmp_path):
    # The check is not vacuous: a stub whose signature differs from the module fails it.
    stub = (PACKAGE / "_core.pyi").read_text()
    wrong = stub.replace(
        "def schema() -> Dict[str, Any]: ...", "def schema(x: int) -> Dict[str, Any]: ..."
    )
    assert wrong != stub
    fake = tmp_path / "tether_opt"
    fake.mkdir()
    (fake / "__init__.pyi").write_text("")
    (fake / "_core.pyi").write_text(wrong)
    r = _stubtest(MYPYPATH=str(tmp_path))
    assert r.returncode != 0
    assert "tether_opt._core.schema" in r.stdout, r.stdout + r.stderr
