# Type stubs of the compiled module tether_opt._core (crates/py/src), checked against the
# built module by mypy's stubtest in the test suite (crates/py/tests/test_stubs.py).
from typing import Any, Callable, Dict, List, Optional, Tuple

__all__ = [
    "__version__",
    "MAX_DOCUMENT_BYTES",
    "MAX_DEPTH",
    "SAMPLE_COLUMNS",
    "simulate",
    "solve",
    "verify",
    "pareto",
    "schema",
    "dispersion",
    "dispersion_merge",
    "dispersion_figure",
    "plot_solve",
    "plot_simulate",
    "plot_pareto",
    "_time_rust",
]

__version__: str
MAX_DOCUMENT_BYTES: int
MAX_DEPTH: int
SAMPLE_COLUMNS: List[str]

def simulate(name: str, document: bytes) -> Dict[str, Any]: ...
def solve(
    name: str,
    config: bytes,
    progress: Optional[Callable[[int, int], Any]] = None,
    cancel: Optional[Any] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]: ...
def verify(
    name: str,
    document: bytes,
    progress: Optional[Callable[[int, int], Any]] = None,
    cancel: Optional[Any] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]: ...
def pareto(
    name: str,
    config: bytes,
    points: int,
    progress: Optional[Callable[[int, int], Any]] = None,
    cancel: Optional[Any] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]: ...
def schema() -> Dict[str, Any]: ...
def dispersion(
    config: bytes,
    shard: Optional[Tuple[int, int]] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
    cancel: Optional[Any] = None,
    timeout: Optional[float] = None,
    method: Optional[str] = None,
) -> Dict[str, Any]: ...
def dispersion_merge(shards: List[bytes]) -> Dict[str, Any]: ...
def dispersion_figure(
    config: bytes,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
    cancel: Optional[Any] = None,
    timeout: Optional[float] = None,
    method: Optional[str] = None,
) -> Tuple[Dict[str, Any], str]: ...
def plot_solve(config: bytes, result: Dict[str, Any]) -> str: ...
def plot_simulate(results: List[Dict[str, Any]]) -> str: ...
def plot_pareto(result: Dict[str, Any]) -> str: ...
def _time_rust(op: str, document: bytes, repeat: int) -> List[float]: ...
