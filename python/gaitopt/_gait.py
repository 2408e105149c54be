"""The result of a solve: :class:`Gait`."""

from __future__ import annotations

import html
import json
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _native


class Gait:
    """An energy-optimal gait: the JSON document of ``gaitopt solve --json``.

    Every top-level key of that document is an attribute of the same name
    (read from the document, so a key the JSON gains is an attribute too);
    ``samples`` is a dict of 1-D numpy arrays. ``gait["key"]`` reads the same
    value. Every quantity is non-dimensional: leg length l, body mass m and
    gravity g are 1, so lengths are in leg lengths, times in sqrt(l/g),
    speeds in sqrt(g l), forces in body weights m g, and work, energy and
    moments in m g l.

    The main figures (every key: ``docs/src/guide/outputs.md``):

    - ``metabolic_cost``: the cost per stride of the cost model at this gait,
      without smoothing (for the ``work`` cost, b1 W+ + b2 W-, in m g l);
    - ``cost``: the cost per stride as minimised; equal to
      ``metabolic_cost`` when ``cost_formulation`` is ``"exact"`` (the
      default), the smoothed cost when it is ``"smoothed"``;
    - ``cost_formulation``: ``"exact"`` or ``"smoothed"``, with
      ``cost_smoothing`` its width (epsilon of [P]+-, in m g sqrt(g l); 0
      when exact);
    - ``objective``: what the solver minimised, ``cost`` plus the control
      ``regularization`` (per unit distance with a free stride);
    - ``cost_of_transport``: ``metabolic_cost`` / D (dimensionless);
    - ``positive_work`` / ``negative_work``: muscle work per stride (m g l);
    - ``gait_class``: ``walk``, ``run``, ``grounded_run``, ``skip``,
      ``gallop``, ``hop`` or ``other``;
    - ``structure``: the phase sequence, e.g. ``"s1 d s2 d"``;
    - ``phases``: a list of ``{"kind", "start", "duration"}`` (sqrt(l/g));
    - ``speed`` V (sqrt(g l)), ``stride_length`` D (l), ``period`` T = D/V;
      ``free_stride`` with ``stride_length="free"`` (else ``None``);
    - ``peak_leg_force`` (m g), ``foot_positions`` (l),
      ``double_support_fraction`` and ``flight_fraction`` (of T);
    - ``solver``, ``resimulation``, ``structures_tried``, ``starts``: how the
      search went; ``spec``: the problem solved, as its TOML fields.
    """

    # Declared for type checkers and readers; the values come from the JSON.
    status: str
    model: str
    cost_model: str
    speed: float
    stride_length: float
    period: float
    structure: str
    gait_class: str
    cost_formulation: str
    cost_smoothing: float
    cost: float
    metabolic_cost: float
    objective: float
    regularization: float
    positive_work: float
    negative_work: float
    leg_positive_work: float
    work_free: bool
    cost_of_transport: float
    phases: List[Dict[str, Any]]
    foot_positions: List[float]
    peak_leg_force: float
    double_support_fraction: float
    flight_fraction: float
    symmetry_error: float
    symmetric: bool
    time_reversal_asymmetry: float
    active_constraints: List[Dict[str, Any]]
    samples: Dict[str, np.ndarray]
    #: With a free stride length (``stride_length="free"``): the optimal D and
    #: T, the bounds, the active bound and ``minimised_cost_of_transport``;
    #: ``None`` when D was fixed (the JSON has no such key then).
    free_stride: Optional[Dict[str, Any]] = None
    starts_at_best: int
    distinct_gaits_at_best: int
    solver: Dict[str, Any]
    total_wall_time_s: float
    resimulation: Dict[str, Any]
    structures_tried: List[Dict[str, Any]]
    starts_not_run: int
    starts: List[Dict[str, Any]]
    warm: bool
    polished_from: Optional[str]
    spec: Dict[str, Any]

    def __init__(self, document: Union[str, Dict[str, Any]]) -> None:
        """A gait from its JSON document (text, or the parsed dict)."""
        if isinstance(document, str):
            text: Optional[str] = document
            doc = json.loads(document)
        else:
            text = None
            doc = document
        if not isinstance(doc, dict) or "samples" not in doc:
            raise ValueError("not a gait document: no `samples` (a failed solve's record?)")
        self._text = text
        self._doc: Dict[str, Any] = doc
        for key, value in doc.items():
            if key.startswith("_") or (hasattr(type(self), key) and callable(getattr(type(self), key))):
                continue  # reachable as gait[key]
            if key == "samples":
                value = {k: np.asarray(v, dtype=float) for k, v in value.items()}
            setattr(self, key, value)

    @classmethod
    def from_json(cls, source: Union[str, "os.PathLike[str]"]) -> "Gait":
        """Read a gait JSON file (``gaitopt solve --json FILE``, ``--out DIR``'s
        ``gait.json``, a sweep's ``gaits/*.json``), or parse JSON text."""
        if isinstance(source, str) and source.lstrip().startswith("{"):
            return cls(source)
        with open(source, encoding="utf-8") as f:
            return cls(f.read())

    def keys(self) -> List[str]:
        """The document's top-level keys (every one is an attribute)."""
        return list(self._doc)

    def __getitem__(self, key: str) -> Any:
        if key == "samples":
            return self.samples
        return self._doc[key]

    def __contains__(self, key: object) -> bool:
        return key in self._doc

    def to_dict(self) -> Dict[str, Any]:
        """The JSON document as plain Python values (``samples`` as lists): a
        deep copy, safe to change."""
        return json.loads(self.to_json())

    def to_json(self, path: Optional[Union[str, "os.PathLike[str]"]] = None) -> str:
        """The JSON document as ``gaitopt solve --json`` writes it (the same
        text, for a gait from a solve); written to ``path`` too if given."""
        text = self._text if self._text is not None else json.dumps(self._doc, indent=2)
        if path is not None:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        return text

    def to_pandas(self) -> Any:
        """The samples as a ``pandas.DataFrame``: one row per sample, one column
        per array (``t``, ``x``, ``y``, ``vx``, ``vy``, ``leg_force_1``, …; the
        knee columns only for kneed legs), as ``gaitopt solve --csv``."""
        import pandas as pd

        return pd.DataFrame({k: v for k, v in self.samples.items()})

    def to_html(self) -> str:
        """The self-contained animated viewer page of ``gaitopt view`` (no
        network; plays from ``file://``)."""
        return _native.view_page(self.to_json())

    def _repr_html_(self) -> str:
        # In Jupyter: the viewer page in an iframe, so that its script and
        # styles cannot touch the notebook's (nor the notebook's it).
        page = html.escape(self.to_html(), quote=True)
        return (
            f'<iframe srcdoc="{page}" style="width: 100%; height: 640px; border: 0" '
            f'sandbox="allow-scripts" title="gaitopt viewer: {html.escape(self.structure)}">'
            "</iframe>"
        )

    def __repr__(self) -> str:
        return (
            f"<Gait {self.gait_class} ({self.structure}) V={self.speed:g} "
            f"D={self.stride_length:g}: metabolic cost {self.metabolic_cost:.6g} "
            f"per stride, cost of transport {self.cost_of_transport:.6g}>"
        )
