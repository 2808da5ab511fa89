"""Readback without a copy: the arrays a frame returns are views of the very buffer the device
wrote them into, kept mapped for as long as any view of them lives.

A frame's pixels (and deferred Phong's record of objects, faces and depths) are written into a
mappable buffer taken from a ReadbackPool; `lend` maps it and hands out its bytes as a numpy
array, and once the last view of that array is freed the buffer goes back to the pool, to be
unmapped and written again. A caller that keeps its pictures keeps their buffers (as it would
keep copies); one that drops each picture before the next reuses one buffer throughout.
"""

from __future__ import annotations

import collections
import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

# Buffers kept unmapped for later frames; more that come back are destroyed.
FREE_BUFFERS_KEPT = 2


class _MappedBytes:
    """The mapped range as numpy sees it (through __array_interface__, writable: the memory is
    the caller's until the buffer is unmapped, which waits for this object to die). Every view
    of the array made from it has this object as its base."""

    def __init__(self, mapped: memoryview, address: int) -> None:
        self._mapped = mapped   # the mapping's own view, released when the buffer is unmapped
        self.__array_interface__ = {"shape": (len(mapped),), "typestr": "|u1",
                                    "data": (address, False), "version": 3}


class ReadbackPool:
    """Mappable buffers of one size, made by `create` where none is free."""

    def __init__(self, create: Callable[[], Any]) -> None:
        self._create = create
        self._free: list[Any] = []
        # appended to by finalizers, which may run in any thread, at any time
        self._returned: collections.deque[Any] = collections.deque()
        self.made = 0

    def take(self) -> Any:
        """An unmapped buffer the device may write into: one whose arrays have all been freed,
        or a new one. Give it to `lend` or back to `put_back`."""
        while self._returned:
            buffer = self._returned.popleft()
            buffer.unmap()
            self.put_back(buffer)
        if self._free:
            return self._free.pop()
        self.made += 1
        return self._create()

    def put_back(self, buffer: Any) -> None:
        """An unmapped buffer that no array views, for a later frame."""
        if len(self._free) < FREE_BUFFERS_KEPT:
            self._free.append(buffer)
        else:
            buffer.destroy()

    def lend(self, buffer: Any, read_mode: int) -> np.ndarray:
        """The buffer's bytes, mapped (once the device has written them), as a uint8 array;
        the buffer comes back to the pool when the array and every view of it are freed."""
        buffer.map_sync(read_mode)
        mapped = buffer.read_mapped(copy=False)
        address = np.frombuffer(mapped, np.uint8).ctypes.data
        owner = _MappedBytes(mapped, address)
        weakref.finalize(owner, self._returned.append, buffer)
        return np.asarray(owner)
