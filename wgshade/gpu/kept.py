"""Values kept for the very objects they were made from: uploaded meshes, bind groups of buffers,
radiosity solutions. One cache, written once, for every such reuse."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from typing import Generic, TypeVar

T = TypeVar("T")


class KeptByIdentity(Generic[T]):
    """Values made from `objects` (told apart by identity, `is`, not by `==`: a mesh changed
    in place is the same mesh) and a `key` of plain values beside them.

    The objects are held with the value: while an entry lives, no new object can take one of
    their ids and find a value made for another. At most `capacity` entries are kept, the
    least recently used dropped first (the scene being animated is the one worth keeping)."""

    def __init__(self, capacity: int = 1) -> None:
        self.capacity = capacity
        self._entries: OrderedDict[Hashable, tuple[tuple[object, ...], T]] = OrderedDict()

    def get(self, objects: Sequence[object], key: Hashable, make: Callable[[], T]) -> T:
        """The value kept for these objects and key, else make()'s, kept."""
        full = (tuple(id(obj) for obj in objects), key)
        entry = self._entries.get(full)
        if entry is not None and all(a is b for a, b in zip(entry[0], objects)):
            self._entries.move_to_end(full)
            return entry[1]
        value = make()
        self._entries[full] = (tuple(objects), value)
        while len(self._entries) > self.capacity:
            self._entries.popitem(last=False)
        return value

    def keep_only(self, wanted: Callable[[tuple[object, ...]], bool]) -> None:
        """Drop the entries whose objects are no longer `wanted`."""
        for full, (objects, _) in list(self._entries.items()):
            if not wanted(objects):
                del self._entries[full]
