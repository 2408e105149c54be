"""Progress of a solve (starts) or a sweep (points): a tqdm bar when tqdm is
installed (the notebook widget when ipywidgets is too), else a plain line
on stderr at most every few seconds."""

from __future__ import annotations

import sys
import time
from typing import Any, Optional

#: Seconds between the plain lines printed without tqdm.
PLAIN_INTERVAL = 5.0


def _tqdm_class() -> Any:
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return None
    try:
        import ipywidgets  # noqa: F401
        from IPython import get_ipython

        shell = get_ipython()
        if shell is not None and "IPKernelApp" in shell.config:
            from tqdm.notebook import tqdm as notebook_tqdm

            return notebook_tqdm
    except Exception:  # not in a notebook, or no widgets: the text bar
        pass
    from tqdm.std import tqdm as std_tqdm

    return std_tqdm


class Progress:
    """A callable ``progress(done, total, message)`` that the native code
    calls from the waiting thread (never from a worker), with the GIL held.

    ``enabled=False`` shows nothing.
    """

    def __init__(self, enabled: bool, unit: str, desc: str) -> None:
        self.enabled = enabled
        self.unit = unit
        self.desc = desc
        self._bar: Any = None
        self._tqdm = _tqdm_class() if enabled else None
        self._last_line = 0.0
        self._printed = False

    def __call__(self, done: int, total: int, message: str) -> None:
        if not self.enabled:
            return
        if self._tqdm is not None:
            if self._bar is None:
                self._bar = self._tqdm(
                    total=total, initial=done, unit=self.unit, desc=self.desc, leave=False
                )
            bar = self._bar
            if bar.total != total:
                bar.total = total
            bar.update(done - bar.n)
            if message:
                bar.set_postfix_str(message, refresh=False)
            bar.refresh()
            return
        now = time.monotonic()
        if now - self._last_line >= PLAIN_INTERVAL or (done == total and self._printed):
            self._last_line = now
            self._printed = True
            tail = f", {message}" if message else ""
            print(f"{self.desc}: {done}/{total} {self.unit}{tail}", file=sys.stderr, flush=True)

    def close(self) -> None:
        """End the bar (it is removed: ``leave=False``)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: Optional[object]) -> None:
        self.close()
