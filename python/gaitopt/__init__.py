"""gaitopt: energy-optimal walking and running gaits of the simple biped
models of Srinivasan (2011), from Python.

>>> import gaitopt
>>> walk = gaitopt.solve(speed=0.4, stride_length=1.2, intervals=40)
>>> walk.gait_class, round(walk.metabolic_cost, 4)    # m g l per stride
('walk', 0.0592)

Every quantity is non-dimensional: leg length l, body mass m and gravity g
are 1 (lengths in l, times in sqrt(l/g), speeds in sqrt(g l), forces in
m g, work in m g l). The Rust crates do the work; this package is a thin
front end with the same spec fields, defaults and messages as the
``gaitopt`` command line.
"""

from . import _native
from ._api import NoGaitError, SpecWarning, problem_spec, solve, sweep
from ._gait import Gait

__version__: str = _native.version()

#: Every spec field name and alias that :func:`solve` and :func:`sweep` take
#: as keyword arguments (as in TOML).
FIELDS = tuple(_native.field_names())

__all__ = [
    "FIELDS",
    "Gait",
    "NoGaitError",
    "SpecWarning",
    "problem_spec",
    "solve",
    "sweep",
    "__version__",
]
