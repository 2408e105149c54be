"""Ctrl-C during gaitopt.solve raises KeyboardInterrupt promptly: SIGINT is
sent to a Python process in the middle of a long solve, which reports when
the exception reached it (time.monotonic is one clock for every process)."""

from __future__ import annotations

import signal
import statistics
import subprocess
import sys
import time

from conftest import python_env

SCRIPT = """
import signal, sys, time, gaitopt
# Python leaves SIGINT ignored when it starts with it ignored (a test run
# from a background job): install the KeyboardInterrupt handler explicitly
signal.signal(signal.SIGINT, signal.default_int_handler)
print("solving", flush=True)
try:
    gaitopt.solve(speed=0.4, stride_length=1.2, intervals=400, starts=4, progress=False)
except KeyboardInterrupt:
    print(f"interrupted {time.monotonic()!r}", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""

#: What is asserted: the median of the runs within the 100 ms promised (a
#: 10 ms signal poll, then at most 20 ms of grace for the starts to stop),
#: and every run within a second, a margin for a loaded 2-core machine.
#: The measured figures are printed.
MEDIAN_BOUND_S = 0.1
BOUND_S = 1.0


def interrupt_once(delay: float) -> float:
    p = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=python_env())
    assert p.stdout is not None
    assert p.stdout.readline().strip() == "solving"
    time.sleep(delay)  # into the solve
    assert p.poll() is None, "the solve ended before the interrupt"
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (p.returncode, out, err)
    caught = float(out.split("interrupted ", 1)[1].split()[0])
    return caught - sent


def test_ctrl_c_during_solve_raises_keyboard_interrupt_promptly() -> None:
    latencies = [interrupt_once(delay) for delay in (0.5, 0.8, 1.1, 1.4, 1.7)]
    print(f"\nKeyboardInterrupt latency: {', '.join(f'{1e3 * x:.1f} ms' for x in latencies)}"
          f" (median {1e3 * statistics.median(latencies):.1f} ms)")
    assert statistics.median(latencies) < MEDIAN_BOUND_S, latencies
    assert max(latencies) < BOUND_S, latencies
