# Type stubs of the extension module gaitopt._native (crates/python). The
# public API is gaitopt.solve, gaitopt.sweep, gaitopt.problem_spec and
# gaitopt.Gait; these are their building blocks.
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

Progress = Callable[[int, int, str], None]

def solve(
    config: Optional[str],
    fields: Dict[str, Any],
    threads: Optional[int] = None,
    polish: bool = True,
    verbose: bool = False,
    progress: Optional[Progress] = None,
) -> Tuple[Optional[str], str, str, List[str]]:
    """(JSON text or None, status, message, warnings)."""

def sweep(
    config: Optional[str],
    fields: Dict[str, Any],
    grid: Sequence[Tuple[str, Any]],
    structures: Optional[str] = None,
    out: Optional[str] = None,
    resume: bool = False,
    cold: bool = False,
    block: Optional[int] = None,
    threads: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> Tuple[List[Tuple[str, str, List[Any]]], List[str]]:
    """([(column, kind, cells)], warnings); kind is str, f64, u64 or bool."""

def problem_spec(config: Optional[str], fields: Dict[str, Any]) -> Tuple[str, List[str]]:
    """(the spec as JSON text, warnings)."""

def view_page(json: str) -> str:
    """The viewer page of a gait's JSON text."""

def version() -> str: ...
def field_names() -> List[str]: ...
