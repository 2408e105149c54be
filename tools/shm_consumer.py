#!/usr/bin/env python3
"""Receive optimal gaits from gaitopt over iceoryx2 shared memory.

Mirrors ``gaitopt_shm::GaitMessage`` (docs/shm.md, docs/gaitopt_shm.h) as a
``ctypes.Structure`` and decodes it zero-copy with numpy.

    python tools/shm_consumer.py --count 1 --timeout 30          # summary line per gait
    python tools/shm_consumer.py --json --count 1                 # one JSON document per line
    python tools/shm_consumer.py --json --full --count 1          # ... with every sample

Requires PyPI ``iceoryx2==0.10.*`` and ``numpy`` (tests/shm/requirements.txt).
Exit codes: 0 when --count gaits arrived (or on SIGINT/SIGTERM without
--count), 1 on --timeout, 2 on an error.

As a library: ``GaitConsumer(service).receive()`` returns a decoded ``dict``
or ``None``; ``decode(message)`` turns a ``GaitMessage`` into a ``dict``.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import sys
import time

import numpy as np

from shm_iox import Subscriber

# -- the layout (docs/shm.md); every constant here must equal crates/shm/src/*.rs ----

TYPE_NAME = "gaitopt::GaitMessage::v2"
LAYOUT_VERSION = 2
MAX_SAMPLES = 4096
MAX_PHASES = 8
NAME_CAPACITY = 32
DEFAULT_SERVICE_NAME = "gaitopt/optimal_gait"

# service settings: every party must request exactly these (docs/shm.md)
HISTORY_SIZE = 1
SUBSCRIBER_MAX_BUFFER_SIZE = 4
MAX_PUBLISHERS = 1
MAX_SUBSCRIBERS = 8
MAX_NODES = 20

FLAG_KNEE_DATA = 0x1
FLAG_SYMMETRIC = 0x2

PHASE_KINDS = {0: None, 1: "s1", 2: "s2", 3: "d", 4: "f"}
MODEL_CODES = {0: None, 1: "telescoping", 2: "kneed", 3: "springy-telescoping", 4: "springy-kneed"}
COST_CODES = {0: None, 1: "work", 2: "generalized", 3: "minetti-alexander", 4: "force-power"}
STRUCTURE_CODES = {
    0: None,
    1: "s1 f s2 f",
    2: "s1 d s2 d",
    3: "f s1 d s2",
    4: "s1 d s1 f",
    5: "s2 d s1 f",
    6: "s2 d s2 f",
}
STATUS_CODES = {0: None, 1: "converged", 2: "acceptable"}

SAMPLE_FIELDS = (
    "t",
    "x",
    "y",
    "vx",
    "vy",
    "leg_force_1",
    "leg_force_2",
    "leg_length_1",
    "leg_length_2",
    "knee_angle_1",
    "knee_angle_2",
    "knee_moment_1",
    "knee_moment_2",
)
KNEE_FIELDS = ("knee_angle_1", "knee_angle_2", "knee_moment_1", "knee_moment_2")


class GaitPhase(ctypes.Structure):
    """One phase: kind code, start, duration (24 bytes)."""

    _fields_ = [
        ("kind", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("start", ctypes.c_double),
        ("duration", ctypes.c_double),
    ]


class GaitHeader(ctypes.Structure):
    """The 456-byte header."""

    _fields_ = [
        ("layout_version", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("sequence", ctypes.c_uint64),
        ("stamp_ns", ctypes.c_uint64),
        ("model_code", ctypes.c_uint32),
        ("cost_code", ctypes.c_uint32),
        ("structure_code", ctypes.c_uint32),
        ("status_code", ctypes.c_uint32),
        ("speed", ctypes.c_double),
        ("stride_length", ctypes.c_double),
        ("period", ctypes.c_double),
        ("cost", ctypes.c_double),
        ("positive_work", ctypes.c_double),
        ("negative_work", ctypes.c_double),
        ("cost_of_transport", ctypes.c_double),
        ("foot_positions", ctypes.c_double * 2),
        ("peak_leg_force", ctypes.c_double),
        ("double_support_fraction", ctypes.c_double),
        ("flight_fraction", ctypes.c_double),
        ("symmetry_error", ctypes.c_double),
        ("sample_count", ctypes.c_uint32),
        ("phase_count", ctypes.c_uint32),
        ("phases", GaitPhase * MAX_PHASES),
        ("structure_name", ctypes.c_char * NAME_CAPACITY),
        ("model_name", ctypes.c_char * NAME_CAPACITY),
        ("cost_name", ctypes.c_char * NAME_CAPACITY),
        ("metabolic_cost", ctypes.c_double),  # v2: exact, unsmoothed cost
        ("objective", ctypes.c_double),  # v2: cost + regularization
    ]


class GaitMessage(ctypes.Structure):
    """The whole payload (426 440 bytes, alignment 8)."""

    _fields_ = [("header", GaitHeader)] + [
        (name, ctypes.c_double * MAX_SAMPLES) for name in SAMPLE_FIELDS
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name; must equal Rust's #[type_name]."""
        return TYPE_NAME


assert ctypes.sizeof(GaitPhase) == 24
assert ctypes.sizeof(GaitHeader) == 456
assert ctypes.sizeof(GaitMessage) == 426440
assert ctypes.alignment(GaitMessage) == 8


def _text(raw: bytes) -> str:
    return raw.split(b"\0", 1)[0].decode("ascii", "replace")


def decode(msg: GaitMessage, full: bool = False) -> dict:
    """Decode a message into plain Python values (copies; exact float64).

    Every array appears as ``{"first", "last", "len"}``; with ``full`` also
    ``"values"`` (the whole valid part). Empty arrays have first/last None.
    """
    h = msg.header
    if h.layout_version != LAYOUT_VERSION:
        raise ValueError(f"layout version {h.layout_version}, expected {LAYOUT_VERSION}")
    n = int(h.sample_count)
    if n > MAX_SAMPLES or h.phase_count > MAX_PHASES:
        raise ValueError(f"{n} samples / {h.phase_count} phases exceed the capacity")
    phases = [
        {
            "kind": PHASE_KINDS.get(p.kind, "?"),
            "kind_code": int(p.kind),
            "start": float(p.start),
            "duration": float(p.duration),
        }
        for p in list(h.phases)[: h.phase_count]
    ]
    out = {
        "layout_version": int(h.layout_version),
        "flags": int(h.flags),
        "knee_data": bool(h.flags & FLAG_KNEE_DATA),
        "symmetric": bool(h.flags & FLAG_SYMMETRIC),
        "sequence": int(h.sequence),
        "stamp_ns": int(h.stamp_ns),
        "model_code": int(h.model_code),
        "model": _text(h.model_name),
        "cost_code": int(h.cost_code),
        "cost_model": _text(h.cost_name),
        "structure_code": int(h.structure_code),
        "structure": _text(h.structure_name),
        "status_code": int(h.status_code),
        "status": STATUS_CODES.get(h.status_code),
        "speed": float(h.speed),
        "stride_length": float(h.stride_length),
        "period": float(h.period),
        "cost": float(h.cost),
        "metabolic_cost": float(h.metabolic_cost),
        "objective": float(h.objective),
        "positive_work": float(h.positive_work),
        "negative_work": float(h.negative_work),
        "cost_of_transport": float(h.cost_of_transport),
        "foot_positions": [float(h.foot_positions[0]), float(h.foot_positions[1])],
        "peak_leg_force": float(h.peak_leg_force),
        "double_support_fraction": float(h.double_support_fraction),
        "flight_fraction": float(h.flight_fraction),
        "symmetry_error": float(h.symmetry_error),
        "sample_count": n,
        "phase_count": int(h.phase_count),
        "phases": phases,
        "arrays": {},
    }
    for name in SAMPLE_FIELDS:
        # zero-copy view into shared memory, then copy what we keep
        view = np.ctypeslib.as_array(getattr(msg, name))[:n]
        entry = {
            "len": n,
            "first": float(view[0]) if n else None,
            "last": float(view[-1]) if n else None,
        }
        if full:
            entry["values"] = view.tolist()
        out["arrays"][name] = entry
    return out


class GaitConsumer(Subscriber):
    """A subscriber of the gaitopt gait service."""

    def __init__(self, service: str = DEFAULT_SERVICE_NAME):
        super().__init__(GaitMessage, service, "gaitopt-py-consumer", history_size=HISTORY_SIZE,
                         buffer_size=SUBSCRIBER_MAX_BUFFER_SIZE, max_publishers=MAX_PUBLISHERS,
                         max_subscribers=MAX_SUBSCRIBERS, max_nodes=MAX_NODES)

    def receive(self, full: bool = False) -> dict | None:
        """The next queued gait, decoded, or None."""
        sample = self.subscriber.receive()
        if sample is None:
            return None
        try:
            return decode(sample.payload().contents, full=full)
        finally:
            sample.delete()


def _summary(g: dict) -> str:
    phases = " ".join(f"{p['kind']}:{p['duration']:.4f}" for p in g["phases"])
    return (
        f"gait #{g['sequence']} structure=\"{g['structure']}\" V={g['speed']!r} "
        f"D={g['stride_length']!r} cost={g['cost']!r} W+={g['positive_work']!r} "
        f"samples={g['sample_count']} phases=[{phases}] knee={g['knee_data']}"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--service", default=DEFAULT_SERVICE_NAME, help="iceoryx2 service name")
    ap.add_argument("--count", type=int, help="exit after this many gaits")
    ap.add_argument("--timeout", type=float, help="give up (exit 1) after SECS")
    ap.add_argument("--json", action="store_true", help="print one JSON document per gait")
    ap.add_argument("--full", action="store_true", help="with --json: include every sample")
    ap.add_argument("--poll-ms", type=float, default=5.0, help="poll period, ms")
    a = ap.parse_args(argv)
    try:
        consumer = GaitConsumer(a.service)
    except Exception as e:  # iceoryx2 raises its own exception types
        print(f"error: cannot open shared-memory service `{a.service}`: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(f"listening on `{a.service}`", file=sys.stderr, flush=True)
    start = time.monotonic()
    received = 0
    try:
        while True:
            while True:
                try:
                    g = consumer.receive(full=a.full)
                except ValueError as e:
                    print(f"error: invalid gait message: {e}", file=sys.stderr)
                    return 2
                if g is None:
                    break
                print(json.dumps(g) if a.json else _summary(g), flush=True)
                received += 1
                if a.count is not None and received >= a.count:
                    return 0
            if a.timeout is not None and time.monotonic() - start >= a.timeout:
                print(f"timeout: {received} gait(s) received", file=sys.stderr)
                return 1
            if not consumer.wait(a.poll_ms / 1000.0):
                return 0
    finally:
        consumer.close()


if __name__ == "__main__":
    sys.exit(main())
