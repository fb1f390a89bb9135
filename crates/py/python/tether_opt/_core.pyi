# Type stubs of the compiled module tether_opt._core (crates/py/src).
from typing import Any, Callable, Dict, Optional

__version__: str

def simulate(name: str, document: bytes) -> Dict[str, Any]: ...
def solve(
    name: str, config: bytes, progress: Optional[Callable[[int, int], Any]] = None
) -> Dict[str, Any]: ...
def verify(name: str, document: bytes) -> Dict[str, Any]: ...
def pareto(
    name: str,
    config: bytes,
    points: int,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]: ...
def schema() -> Dict[str, Any]: ...
