"""Interrupts at step boundaries: SIGINT and SIGTERM end a run cleanly instead of mid-step.

A signal raised as ``KeyboardInterrupt`` can land anywhere in a step — after the drift and
before the forces, or between two components — and a checkpoint taken then is a state no
uninterrupted run ever passed through. ``DeferredInterrupts`` records the first SIGINT or
SIGTERM instead; the time loop finishes the step it is in, checkpoints and raises
``RunInterrupted``. A second signal raises at once (the last complete checkpoint stays valid:
checkpoints are written to a temporary file and renamed).
"""
from __future__ import annotations

import signal
import threading


class RunInterrupted(KeyboardInterrupt):
    """The run stopped at a step boundary on SIGINT or SIGTERM, after writing its checkpoint."""

    def __init__(self, signal_name, step):
        super().__init__(f"{signal_name} at step {step}")
        self.signal_name, self.step = signal_name, int(step)


class DeferredInterrupts:
    """Context manager: the first SIGINT/SIGTERM sets ``received`` (its name); a second raises.

    Handlers can only be installed from the main thread; elsewhere (a worker thread) signals
    keep their usual behaviour and ``received`` stays None.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.received = None
        self._previous = {}

    def _handler(self, number, frame):
        if self.received is not None:
            raise KeyboardInterrupt(f"second {signal.Signals(number).name}: stopping at once")
        self.received = signal.Signals(number).name

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for number in self.SIGNALS:
                self._previous[number] = signal.signal(number, self._handler)
        return self

    def __exit__(self, *exc):
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        self._previous.clear()
        return False
