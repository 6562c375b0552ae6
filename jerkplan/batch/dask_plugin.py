"""A Dask worker plugin: the workers of a `LocalCluster` the sweep started leave Ctrl-C to it.

A terminal's Ctrl-C reaches every process of its group, the cluster's worker processes
included; without this each would print a traceback while the sweep stops them itself.
Imported only on the Dask path (it needs ``distributed``).
"""

from __future__ import annotations

import signal
import threading
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin


class IgnoreInterrupts(WorkerPlugin):
    """On each worker: ignore SIGINT (the client ends the cluster)."""

    name = "jerkplan-ignore-interrupts"

    def setup(self, worker: Any) -> None:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
