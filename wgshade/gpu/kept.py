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
        found = self.find(objects, key)
        if found is not None:
            return found
        value = make()
        self.put(objects, key, value)
        return value

    def find(self, objects: Sequence[object], key: Hashable) -> T | None:
        entry = self._entries.get(self._full_key(objects, key))
        if entry is None or not all(a is b for a, b in zip(entry[0], objects)):
            return None
        self._entries.move_to_end(self._full_key(objects, key))
        return entry[1]

    def put(self, objects: Sequence[object], key: Hashable, value: T) -> None:
        self._entries[self._full_key(objects, key)] = (tuple(objects), value)
        while len(self._entries) > self.capacity:
            self._entries.popitem(last=False)

    def keep_only(self, wanted: Callable[[tuple[object, ...]], bool]) -> None:
        """Drop the entries whose objects are no longer `wanted`."""
        for full, (objects, _) in list(self._entries.items()):
            if not wanted(objects):
                del self._entries[full]

    def clear(self) -> None:
        self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)

    @staticmethod
    def _full_key(objects: Sequence[object], key: Hashable) -> Hashable:
        return tuple(id(obj) for obj in objects), key
