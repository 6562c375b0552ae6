"""A small thread-safe memo owned by one object, for results that are a function of it.

A `Problem` owns one (`Problem.judgements`): the limits package keeps there the last few
motions it judged from scratch, so that the judgements of one run (the certificate, the
polish's start, the infeasibility list, the report) read one computation instead of
repeating it (`jerkplan.limits.limit_set`). The memo lives and dies with its owner, holds
nothing of any other, and pickles and deep-copies empty (a copy is another owner).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Hashable
from typing import Any


class Memo:
    """The last ``capacity`` values stored, by key; least recently used dropped first.

    Args:
        capacity: most entries held.
    """

    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self._entries: OrderedDict[Hashable, object] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> object | None:
        """The value stored under ``key`` (now the most recently used), or None."""
        with self._lock:
            if key not in self._entries:
                return None
            self._entries.move_to_end(key)
            return self._entries[key]

    def put(self, key: Hashable, value: object) -> None:
        """Store ``value`` under ``key``, dropping the least recently used beyond capacity."""
        with self._lock:
            self._entries[key] = value
            self._entries.move_to_end(key)
            while len(self._entries) > self.capacity:
                self._entries.popitem(last=False)

    def clear(self) -> None:
        """Forget every entry."""
        with self._lock:
            self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickled, copied and deep-copied empty: the copy belongs to another owner."""
        return (Memo, (self.capacity,))
