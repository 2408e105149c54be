#!/usr/bin/env python3
"""ctypes mirror of gaitopt's shared-memory setpoint (docs/shm.md, "Setpoint
stream"; Rust: gaitopt_shm::SetpointMessage, C: docs/gaitopt_shm.h) and a
small consumer.

    .venv/bin/python tools/shm_setpoint.py --service gaitopt/setpoint --count 10 --json

As a library: ``SetpointConsumer(service).receive()`` returns the next
``SetpointMessage`` (a ctypes copy) or None."""

from __future__ import annotations

import argparse
import ctypes
import json
import sys
import time

from shm_iox import Subscriber

DEFAULT_SERVICE_NAME = "gaitopt/setpoint"
TYPE_NAME = "gaitopt::SetpointMessage::v1"
LAYOUT_VERSION = 1
HISTORY_SIZE = 1
SUBSCRIBER_MAX_BUFFER_SIZE = 32
MAX_PUBLISHERS = 1
MAX_SUBSCRIBERS = 8
MAX_NODES = 20
FLAG_KNEED = 1
GAIT_CLASSES = ["other", "walk", "run", "grounded_run", "skip", "gallop", "hop", "pendular_run"]
SOURCES = ["unstated", "library", "solved", "blend", "transition"]  # SetpointMessage.source codes

V3 = ctypes.c_double * 3


class SetpointLeg(ctypes.Structure):
    """One leg (88 bytes)."""

    _fields_ = [
        ("force_n", V3),
        ("foot_position_m", V3),
        ("leg_length_m", ctypes.c_double),
        ("knee_angle_rad", ctypes.c_double),
        ("knee_velocity_radps", ctypes.c_double),
        ("knee_moment_nm", ctypes.c_double),
        ("contact", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]


class SetpointMessage(ctypes.Structure):
    """The whole payload (336 bytes, alignment 8)."""

    _fields_ = [
        ("layout_version", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("sequence", ctypes.c_uint64),
        ("stamp_ns", ctypes.c_uint64),
        ("monotonic_ns", ctypes.c_uint64),
        ("stride_index", ctypes.c_uint64),
        ("gait_class", ctypes.c_uint32),
        ("source", ctypes.c_uint32),
        ("phase", ctypes.c_double),
        ("commanded_speed_mps", ctypes.c_double),
        ("actual_speed_mps", ctypes.c_double),
        ("stride_length_m", ctypes.c_double),
        ("stride_period_s", ctypes.c_double),
        ("com_position_m", V3),
        ("com_velocity_mps", V3),
        ("com_acceleration_mps2", V3),
        ("legs", SetpointLeg * 2),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name; must equal Rust's #[type_name]."""
        return TYPE_NAME


assert ctypes.sizeof(SetpointLeg) == 88
assert ctypes.sizeof(SetpointMessage) == 336


def to_dict(m: SetpointMessage) -> dict:
    """A JSON-ready dict of a message."""
    leg = lambda l: dict(  # noqa: E731
        force_n=list(l.force_n), foot_position_m=list(l.foot_position_m),
        leg_length_m=l.leg_length_m, knee_angle_rad=l.knee_angle_rad,
        knee_velocity_radps=l.knee_velocity_radps, knee_moment_nm=l.knee_moment_nm,
        contact=bool(l.contact))
    return dict(
        layout_version=m.layout_version, kneed=bool(m.flags & FLAG_KNEED),
        sequence=m.sequence, stamp_ns=m.stamp_ns, monotonic_ns=m.monotonic_ns,
        stride_index=m.stride_index,
        gait_class=GAIT_CLASSES[m.gait_class] if m.gait_class < len(GAIT_CLASSES) else "other",
        source=SOURCES[m.source] if m.source < len(SOURCES) else "unstated",
        phase=m.phase, commanded_speed_mps=m.commanded_speed_mps,
        actual_speed_mps=m.actual_speed_mps, stride_length_m=m.stride_length_m,
        stride_period_s=m.stride_period_s, com_position_m=list(m.com_position_m),
        com_velocity_mps=list(m.com_velocity_mps),
        com_acceleration_mps2=list(m.com_acceleration_mps2),
        legs=[leg(m.legs[0]), leg(m.legs[1])])


class SetpointConsumer(Subscriber):
    """A subscriber of the gaitopt setpoint service."""

    def __init__(self, service: str = DEFAULT_SERVICE_NAME):
        super().__init__(SetpointMessage, service, "gaitopt-py-setpoint", history_size=HISTORY_SIZE,
                         buffer_size=SUBSCRIBER_MAX_BUFFER_SIZE, max_publishers=MAX_PUBLISHERS,
                         max_subscribers=MAX_SUBSCRIBERS, max_nodes=MAX_NODES)

    def receive(self) -> SetpointMessage | None:
        """The next queued setpoint (a copy), or None. Raises ValueError on
        another layout version."""
        sample = self.subscriber.receive()
        if sample is None:
            return None
        try:
            m = SetpointMessage.from_buffer_copy(sample.payload().contents)
        finally:
            sample.delete()
        if m.layout_version != LAYOUT_VERSION:
            raise ValueError(f"setpoint layout version {m.layout_version}, expected {LAYOUT_VERSION}")
        return m


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--service", default=DEFAULT_SERVICE_NAME)
    ap.add_argument("--count", type=int, default=10, help="setpoints to print")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds without a setpoint before giving up")
    ap.add_argument("--json", action="store_true", help="one JSON object per line")
    a = ap.parse_args()
    c = SetpointConsumer(a.service)
    got, last = 0, time.monotonic()
    while got < a.count:
        m = c.receive()
        if m is None:
            if time.monotonic() - last > a.timeout:
                print(f"timeout: {got} setpoint(s) received", file=sys.stderr)
                return 1
            time.sleep(0.0005)
            continue
        last = time.monotonic()
        got += 1
        d = to_dict(m)
        print(json.dumps(d) if a.json else
              f"#{d['sequence']} stride {d['stride_index']} phase {d['phase']:.4f} {d['gait_class']} "
              f"v {d['actual_speed_mps']:.3f} m/s x {d['com_position_m'][0]:.4f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
