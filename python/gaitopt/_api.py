"""solve, sweep and problem_spec: the Python face of ``gaitopt solve`` and
``gaitopt sweep``."""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, Dict, Mapping, Optional, Sequence, Union

from . import _native
from ._gait import Gait
from ._progress import Progress

PathLike = Union[str, "os.PathLike[str]"]


class NoGaitError(RuntimeError):
    """The search found no gait: every start ended infeasible, or none
    converged (iteration or time limit). ``status`` is the CLI's status word
    (``infeasible``, ``not_converged``, ``time_limit``)."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


class SpecWarning(UserWarning):
    """A spec setting that has no effect, or a config setting that a keyword
    argument dropped (the CLI's ``warning:`` lines)."""


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays, tuples and paths as plain
    Python values, so that they convert to TOML."""
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    tolist = getattr(value, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return _plain(tolist())
    if isinstance(value, (list, tuple, range)):
        return [_plain(v) for v in value]
    return value


def _fields(spec: Mapping[str, Any]) -> Dict[str, Any]:
    return {k: _plain(v) for k, v in spec.items()}


def _warn(messages: Sequence[str]) -> None:
    for m in messages:
        warnings.warn(m, SpecWarning, stacklevel=3)


def _config(config: Optional[PathLike]) -> Optional[str]:
    return None if config is None else os.fspath(config)


def solve(
    *,
    config: Optional[PathLike] = None,
    threads: Optional[int] = None,
    polish: bool = True,
    progress: bool = True,
    verbose: bool = False,
    **spec: Any,
) -> Gait:
    """Find the energy-optimal periodic gait of one problem.

    The problem is the built-in default case (fig. 4a: walking at V = 0.39,
    D = 1.36), or the TOML file ``config``, with each keyword argument set
    as the spec field of that name, exactly as ``gaitopt solve --config
    CONFIG --FIELD VALUE`` sets it: ``speed`` (V, in sqrt(g l)),
    ``stride_length`` (D, in leg lengths, or ``"free"``), ``model`` (a leg
    name, or a dict with ``kind``, ``stiffness``, ``knee_regularization``),
    ``cost``, ``intervals``, ``starts``, ``max_leg_force``, ``structure``, …
    and the aliases (``V``, ``D``, ``fmax``, ``k``, …). Every quantity is
    non-dimensional (leg length, body mass and g are 1).

    Search options: ``threads`` (workers, 1 to 256; default all cores),
    ``polish`` (the cross-structure polish; ``False`` is ``--no-polish``),
    ``progress`` (a bar: tqdm if installed, else a plain line on stderr),
    ``verbose`` (the solver's iteration log on stderr).

    Raises ``ValueError`` naming the field for an unknown field or a bad
    value (the CLI's message), :class:`NoGaitError` when no gait is found,
    and ``KeyboardInterrupt`` on Ctrl-C (the search is cancelled).
    Warnings of the spec are :class:`SpecWarning`.

    The solve runs on a worker thread with the GIL released.
    """
    with Progress(progress, "starts", "gaitopt solve") as bar:
        text, status, message, spec_warnings = _native.solve(
            _config(config), _fields(spec), threads, polish, verbose, bar
        )
    _warn(spec_warnings)
    if text is None:
        raise NoGaitError(status, message)
    return Gait(text)


def problem_spec(*, config: Optional[PathLike] = None, **spec: Any) -> Dict[str, Any]:
    """The problem that :func:`solve` with the same arguments would solve, as
    its spec fields (a dict, as the TOML is written), validated; nothing is
    solved. Raises ``ValueError`` as :func:`solve` does."""
    text, spec_warnings = _native.problem_spec(_config(config), _fields(spec))
    _warn(spec_warnings)
    return json.loads(text)


def _dtype(kind: str) -> str:
    return {"f64": "float64", "u64": "UInt64", "bool": "boolean", "str": "object"}[kind]


def sweep(
    grid: Mapping[str, Any],
    *,
    structures: Optional[Union[str, Sequence[str]]] = None,
    out: Optional[PathLike] = None,
    resume: bool = False,
    cold: bool = False,
    block: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    config: Optional[PathLike] = None,
    **spec: Any,
) -> Any:
    """Solve a grid of problems, as ``gaitopt sweep``, and return its table.

    ``grid`` maps a numeric spec field (``speed``, ``stride_length``,
    ``stiffness``, …) to its values: a list or array of numbers, or an axis
    spec string as ``--grid`` takes (``"0.2:2.0:10"`` linear with both ends,
    ``"log:a:b:n"``, ``"[x1, x2]"``). The first axis is the slowest. The
    base problem is made from ``config`` and ``**spec`` as for
    :func:`solve`. ``structures``: ``"auto"`` (default: the base spec's),
    ``"all"`` (the six primary structures), or a list such as
    ``["s1 f s2 f", "s1 d s2 d"]``.

    Returns a ``pandas.DataFrame`` with the columns of ``points.csv``: one
    row per (point, structure), ``point_id``, the varied fields, then
    ``structure``, ``gait_class``, ``status``, ``cost``, ``metabolic_cost``,
    ``positive_work``, ``negative_work``, ``cost_of_transport``,
    ``optimal_stride_length``, ``double_support_fraction``,
    ``flight_fraction``, ``peak_leg_force``, ``symmetric``, ``iterations``,
    ``time_s``, ``warm``, ``winner``, ``cost_formulation``,
    ``cost_smoothing``, ``tied_with``, ``resolved``, ``message`` (missing
    values are NaN or ``<NA>``). Costs and work are per stride in m g l,
    speeds in sqrt(g l), lengths in leg lengths, forces in m g, ``time_s``
    in wall-clock seconds.

    With ``out``, the sweep directory is written too (``points.csv``,
    ``points.parquet``, ``gaits/``, ``sweep.json``, ``journal.jsonl``,
    ``plots/``), as ``gaitopt sweep --out``: ``resume=True`` continues a
    sweep there, skipping its journaled points. Without ``out``, it runs in
    a temporary directory, removed afterwards.

    ``cold`` (no continuation), ``block`` (points per continuation block,
    default 20) and ``threads`` are ``--cold``, ``--block`` and
    ``--threads``. Ctrl-C stops the sweep: the finished points stay in
    ``out``'s journal, and ``KeyboardInterrupt`` is raised; the same call
    with ``resume=True`` then finishes the sweep with the same results as an
    uninterrupted run.
    """
    import pandas as pd

    if isinstance(structures, (list, tuple)):
        structures = ",".join(structures)
    axes = [(field, _plain(values)) for field, values in grid.items()]
    with Progress(progress, "points", "gaitopt sweep") as bar:
        columns, spec_warnings = _native.sweep(
            _config(config),
            _fields(spec),
            axes,
            structures,
            None if out is None else os.fspath(out),
            resume,
            cold,
            block,
            threads,
            bar,
        )
    _warn(spec_warnings)
    return pd.DataFrame(
        {name: pd.Series(cells, dtype=_dtype(kind)) for name, kind, cells in columns}
    )
