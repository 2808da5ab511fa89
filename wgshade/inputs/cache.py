"""Loaded inputs kept for reuse, and the files their loading read.

A batch renders many jobs of one scene: its worker loads the scene once (InputCache), and a
picture is out of date when any file its scene was read from has changed (files_read). The
files are noticed through Python's audit hook on `open`, because loading reads more than
wgshade names itself: a scene's #includes and meshes, and through trimesh an OBJ's MTL
libraries and texture images.
"""

from __future__ import annotations

import contextvars
import errno
import gc
import hashlib
import os
import sys
import threading
import warnings
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from types import FrameType
from typing import Any

Digests = dict[str, "str | None"]   # files by real path: the SHA-256 of their bytes


@dataclass
class _Record:
    opened: set[str] = field(default_factory=set)
    loaded: Digests = field(default_factory=dict)   # noted by a cache: digests as loaded


_recording: contextvars.ContextVar[_Record | None] = contextvars.ContextVar(
    "wgshade_files_read", default=None)
_confined: contextvars.ContextVar[str | None] = contextvars.ContextVar(
    "wgshade_reads_confined_to", default=None)
_hook_installed = False
# What Python itself opens while loading (modules imported lazily) is not an input.
_PYTHON_FILES = (".py", ".pyc", ".so", ".pyd")
# Nor is the state of the process or the machine: its bytes change from one read to the next.
_PSEUDO_FOLDERS = ("/proc/", "/sys/", "/dev/")
# The import system's own frames: frozen in CPython, its source files where it is not.
_IMPORT_SYSTEM = ("<frozen importlib.", "<frozen zipimport>",
                  os.path.join(os.path.dirname(os.__file__), "importlib", "_bootstrap"))
_WRITING = os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT
# A garbage collection runs gc.callbacks and finalizers in whichever thread it interrupts
# (Dask's memory monitor reads /proc/<pid>/statm so, in the middle of a scene's loading):
# what they open is not read by the loading.
_collecting = threading.local()


def _python_folders() -> tuple[str, ...]:
    return tuple({os.path.realpath(folder) + os.sep
                  for folder in (sys.prefix, sys.base_prefix, sys.exec_prefix)})


def _on_audit(event: str, arguments: tuple[Any, ...]) -> None:
    if event != "open":
        return
    record, folder = _recording.get(), _confined.get()
    if record is None and folder is None:
        return
    path, mode, flags = arguments
    if not isinstance(path, (str, bytes, os.PathLike)):
        return   # an open file descriptor
    if isinstance(mode, str) and any(letter in mode for letter in "wax+"):
        return
    if mode is None and isinstance(flags, int) and flags & _WRITING:
        return
    real = os.path.realpath(os.fsdecode(path))
    if folder is not None and not real.startswith(folder) and not _importing():
        raise PermissionError(errno.EACCES, "outside the files it may read", os.fsdecode(path))
    if real.endswith(_PYTHON_FILES) or real.startswith(_python_folders()):
        return
    if record is not None and not getattr(_collecting, "active", False) \
            and not real.startswith(_PSEUDO_FOLDERS):
        record.opened.add(real)


def _collection_starts(phase: str, info: dict[str, int]) -> None:
    if phase == "start":
        _collecting.active = True


def _collection_ends(phase: str, info: dict[str, int]) -> None:
    if phase == "stop":
        _collecting.active = False


def _bracket_collections() -> None:
    """Our callbacks first and last of gc.callbacks, around the others' start and stop."""
    for callback in (_collection_starts, _collection_ends):
        if callback in gc.callbacks:
            gc.callbacks.remove(callback)
    gc.callbacks.append(_collection_ends)   # the end first: no collection left marked
    gc.callbacks.insert(0, _collection_starts)


def _importing() -> bool:
    """Whether the open being audited is made while a module is imported (lazily, by the
    import system or a loader of its own such as pytest's): an import system frame among
    open's callers. An input's open is never made by an import."""
    caller: FrameType | None = sys._getframe(2)   # past this function's and the hook's
    while caller is not None:
        if caller.f_code.co_filename.startswith(_IMPORT_SYSTEM):
            return True
        caller = caller.f_back
    return False


def _install_hook() -> None:
    global _hook_installed
    if not _hook_installed:
        sys.addaudithook(_on_audit)   # hooks cannot be removed: it stays, idle, outside here
        _hook_installed = True


@contextmanager
def confined_reads(folder: str) -> Iterator[None]:
    """In this context (thread or task) files outside `folder` cannot be opened for
    reading (PermissionError): what an uploaded scene's includes and meshes may reach."""
    _install_hook()
    token = _confined.set(os.path.join(os.path.realpath(folder), ""))
    try:
        yield
    finally:
        _confined.reset(token)


@contextmanager
def files_read() -> Iterator[Digests]:
    """The files opened for reading in this context (this thread or task), filled in as it
    ends with their SHA-256: as they were loaded where a cache says so (note_files), else as
    the files are then."""
    _install_hook()
    _bracket_collections()
    record, digests = _Record(), {}
    outer = _recording.get()
    token = _recording.set(record)
    try:
        yield digests
    finally:
        _recording.reset(token)
        if outer is not None:
            outer.opened |= record.opened
            outer.loaded.update(record.loaded)
    digests.update({path: record.loaded[path] if path in record.loaded else file_digest(path)
                    for path in sorted(record.opened | record.loaded.keys())})


def note_files(digests: Digests) -> None:
    """Count these files, as loaded, as read in the current files_read() context (a cache
    hit)."""
    current = _recording.get()
    if current is not None:
        current.loaded.update(digests)


def file_digest(path: str) -> str | None:
    """SHA-256 of a file's bytes, or None where it is gone or unreadable."""
    digest = hashlib.sha256()
    try:
        with open(path, "rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    return digest.hexdigest()


@dataclass(frozen=True)
class _Loaded:
    value: Any
    files: Digests                                  # what the loading read, as it read it
    warnings: tuple[warnings.WarningMessage, ...]   # what it warned of, told on every use


class InputCache:
    """The last few loaded inputs by key and the content of the files each was read from:
    an input whose files have changed since is loaded anew."""

    def __init__(self, size: int = 4) -> None:
        self.size = size
        self._entries: OrderedDict[Any, _Loaded] = OrderedDict()

    def get(self, key: Any, load: Callable[[], Any]) -> Any:
        entry = self._entries.pop(key, None)
        if entry is None or any(file_digest(path) != digest
                                for path, digest in entry.files.items()):
            entry = _loaded(load)
        self._entries[key] = entry
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)
        note_files(entry.files)
        _warn_again(entry.warnings)
        return entry.value


def _loaded(load: Callable[[], Any]) -> _Loaded:
    caught: list[warnings.WarningMessage] | None = None
    try:
        with files_read() as files, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            value = load()
    except BaseException:
        _warn_again(caught)
        raise
    return _Loaded(value, files, tuple(caught or ()))


def _warn_again(caught: Sequence[warnings.WarningMessage] | None) -> None:
    for warning in caught or ():
        warnings.warn_explicit(warning.message, warning.category, warning.filename,
                               warning.lineno, source=warning.source)
