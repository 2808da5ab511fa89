"""`wgshade batch`: many pictures from a manifest, on worker processes or a Dask cluster.

A manifest (TOML or JSON) holds `[[job]]` tables whose keys are `wgshade render`'s flags
without their dashes; a list is a sweep, and a table with several sweeps gives every
combination. `frames = N` makes a table an animation of N frames (`orbit = "light"|"eye"`),
one job per frame. Each job is one `wgshade render` command (Job.command) and its picture is
pixel for pixel what that command writes.

Every worker holds one device and one Renderer, and keeps the last scenes it loaded, so that
the jobs of one scene, sent to it in a row, load and upload the scene once. Pictures carry
the hash of what made them (the command and the bytes of every file read) in a PNG text
chunk, and a rerun skips the jobs whose pictures are up to date.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import re
import shlex
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from wgshade.inputs.flags import parse_render, render_flags
from wgshade.scene.errors import InputError

JOB_KEY = "wgshade:job"   # the PNG text chunk with the hash of a picture's inputs
RESULTS_FILE = "results.json"
MAX_ATTEMPTS = 3          # a job whose worker died is tried this often before it is failed
# Keys of a job table that are not render flags.
TABLE_KEYS = ("input", "name", "frames", "frame", "orbit")
# Render flags a batch sets itself, or that write files of their own.
NOT_IN_JOBS = {"output", "depth", "depth_scale", "normals", "ids", "positions", "frames",
               "frame", "orbit_light", "orbit_eye", "help"}
# Render flags that name a file to read: like `input`, relative to the manifest's folder.
PATH_FLAGS = ("camera",)


@dataclass(frozen=True)
class Job:
    """One picture: `wgshade render ARGV -o OUTPUT`."""

    name: str
    argv: tuple[str, ...]
    output: str
    sequence: str | None = None   # the animation whose frames share one divisor (normalise
    peak: float | None = None     # sequence) and, once known, that divisor

    @property
    def command(self) -> str:
        return shlex.join(("wgshade", "render", *self.argv, "-o", self.output))

    @property
    def inputs_hash(self) -> str:
        """What the picture depends on besides the files read: the command and the version."""
        from wgshade.version import __version__

        text = json.dumps({"argv": self.argv, "version": __version__})
        return hashlib.sha256(text.encode()).hexdigest()


@dataclass
class JobResult:
    name: str
    status: str = "rendered"            # rendered | skipped | failed
    seconds: float = 0.0
    sha256: str | None = None           # of the picture's RGBA bytes, row by row
    error: str | None = None
    warnings: list[str] = field(default_factory=list)
    files: dict[str, str | None] = field(default_factory=dict)   # files read: their SHA-256
    png: bytes | None = field(default=None, repr=False)
    peak: float | None = None           # a peak task's answer


# ----- the manifest


def read_manifest(path: str, folder: str) -> list[Job]:
    """The jobs of a manifest, their pictures in `folder`, in the manifest's order, with
    stable names. A manifest that cannot be run is refused whole, naming its table."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such manifest")
    try:
        with open(path, "rb") as stream:
            raw = stream.read()
    except OSError as error:
        raise InputError(f"{path}: cannot read the manifest ({error.strerror})") from None
    data = _parsed_manifest(raw, path)
    defaults = data.get("defaults", {})
    tables = data.get("job", data.get("jobs"))
    unknown = set(data) - {"defaults", "job", "jobs"}
    if unknown:
        raise InputError(f"{path}: unknown section(s) {', '.join(sorted(unknown))}: a manifest "
                         "has [defaults] and [[job]] tables")
    if not isinstance(defaults, dict) or not isinstance(tables, list) or not tables or \
            not all(isinstance(table, dict) for table in tables):
        raise InputError(f"{path}: expected [[job]] tables (a list 'job' of objects in JSON)")
    actions = render_flags()
    base = os.path.dirname(os.path.abspath(path))
    jobs: list[Job] = []
    for number, table in enumerate(tables, 1):
        where = f"{path}: job table {number}"
        spec = {_key(key): value for key, value in {**defaults, **table}.items()}
        jobs += _table_jobs(spec, where, base, folder, actions)
    seen: dict[str, Job] = {}
    for job in jobs:
        if job.name in seen:
            raise InputError(f"{path}: two jobs are named {job.name!r} ({seen[job.name].command}"
                             f" and {job.command}): give the tables names that differ, "
                             "e.g. name = \"{input}-{mode}\"")
        seen[job.name] = job
    return jobs


def _parsed_manifest(raw: bytes, path: str) -> dict[str, Any]:
    if path.lower().endswith(".json"):
        try:
            data = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            line = getattr(error, "lineno", None)
            raise InputError(f"{path}:{line}: not JSON: {getattr(error, 'msg', error)}"
                             if line else f"{path}: not JSON ({error})") from None
    else:
        if sys.version_info >= (3, 11):
            import tomllib
        else:   # pragma: no cover
            import tomli as tomllib
        try:
            data = tomllib.loads(raw.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
            raise InputError(f"{path}: not TOML: {error}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a table of [defaults] and [[job]] tables")
    return data


def _key(key: str) -> str:
    return key.replace("-", "_")


def _is_vector_flag(action: Any) -> bool:
    """Flags whose one value is several numbers (size, eye, tessellation): [0, -5, 0] is one
    value of these, and a list of such lists their sweep."""
    return getattr(action.type, "__name__", "") in ("_size", "_triple", "_tessellation")


def _sweep(key: str, value: Any, action: Any) -> list[Any]:
    if action is not None and _is_vector_flag(action):
        if isinstance(value, list) and value and all(isinstance(item, list) for item in value):
            return value
        return [value]
    if isinstance(value, list):
        if not value:
            raise InputError(f"{key} = []: a sweep needs at least one value")
        return value
    return [value]


def _flag_value(value: Any, action: Any) -> str:
    if isinstance(value, list):
        separator = "x" if getattr(action.type, "__name__", "") == "_size" else ","
        return separator.join(str(item) for item in value)
    return str(value)


def _table_jobs(spec: dict[str, Any], where: str, base: str, folder: str,
                actions: dict[str, Any]) -> list[Job]:
    if "input" not in spec:
        raise InputError(f"{where}: no input (input = \"scene.ray\")")
    for key in spec:
        if key not in TABLE_KEYS and (key not in actions or key in NOT_IN_JOBS):
            hint = " (a batch writes pictures only)" if key in NOT_IN_JOBS else ""
            raise InputError(f"{where}: {key!r} is not a flag of wgshade render{hint}")
    name_template = spec.pop("name", None)
    frames = spec.pop("frames", None)
    chosen_frames = spec.pop("frame", None)
    orbit = spec.pop("orbit", "light")
    if frames is not None and (not isinstance(frames, int) or isinstance(frames, bool)
                               or frames < 1):
        raise InputError(f"{where}: frames must be a whole number of at least 1, got {frames!r}")
    if orbit not in ("light", "eye"):
        raise InputError(f"{where}: orbit must be \"light\" or \"eye\", got {orbit!r}")
    if chosen_frames is not None and frames is None:
        raise InputError(f"{where}: frame needs frames (the animation's length)")
    frame_numbers = list(range(frames)) if frames is not None else [None]
    if chosen_frames is not None:
        frame_numbers = chosen_frames if isinstance(chosen_frames, list) else [chosen_frames]
        for frame in frame_numbers:
            if not isinstance(frame, int) or not 0 <= frame < frames:   # type: ignore[operator]
                raise InputError(f"{where}: frame {frame!r} is not one of 0..{frames - 1}")
    sweeps = {key: _sweep(key, value, actions.get(key)) for key, value in spec.items()}
    swept = [key for key, values in sweeps.items() if len(values) > 1 and key != "input"]
    jobs = []
    for values in itertools.product(*sweeps.values()):
        chosen = dict(zip(sweeps, values))
        source = str(chosen.pop("input"))
        argv = [os.path.normpath(os.path.join(base, source))]
        for key, value in chosen.items():
            action = actions[key]
            if key in PATH_FLAGS:
                value = os.path.normpath(os.path.join(base, str(value)))
            if action.nargs == 0:   # a switch: true sets it
                if not isinstance(value, bool):
                    raise InputError(f"{where}: {key} is a switch: true or false, got {value!r}")
                argv += [action.option_strings[-1]] if value else []
            else:
                argv += [action.option_strings[-1], _flag_value(value, action)]
        stem = os.path.splitext(os.path.basename(source))[0]
        fields = {"input": stem, **{key: _flag_value(value, actions[key])
                                    for key, value in chosen.items()}}
        for frame in frame_numbers:
            name = _job_name(name_template, stem, swept, fields, frame, frames, where)
            frame_argv = list(argv)
            if frame is not None:
                frame_argv += ["--frames", str(frames), "--frame", str(frame)]
                frame_argv += ["--orbit-eye"] if orbit == "eye" else []
            sequence = None
            if frame is not None and chosen.get("normalise") == "sequence":
                sequence = shlex.join(argv + ["--frames", str(frames), orbit])
            jobs.append(Job(name, tuple(frame_argv), os.path.join(folder, name + ".png"),
                            sequence))
    for job in jobs:   # each job's flags as `wgshade render` takes them, or the table refused
        parse_render(job.argv, f"{where} ({job.name})")
    return jobs


def _job_name(template: str | None, stem: str, swept: list[str], fields: dict[str, str],
              frame: int | None, frames: int | None, where: str) -> str:
    if template is not None:
        try:
            name = str(template).format(**fields, frame=frame if frame is not None else "")
        except (KeyError, IndexError, ValueError) as error:
            raise InputError(f"{where}: name {template!r}: no value {error} (names may use "
                             f"{{input}}, {{frame}} and the table's keys)") from None
    else:
        name = "-".join([stem] + [f"{key}_{fields[key]}" for key in swept])
    if frame is not None and (template is None or "{frame" not in str(template)):
        name += f"-f{frame:0{len(str(frames - 1))}d}"   # type: ignore[operator]
    return re.sub(r"[^A-Za-z0-9._+=-]+", "_", name).strip("._") or "job"


# ----- the worker side: one Renderer and the last scenes a process loaded


class _Worker:
    """What one worker process keeps between jobs."""

    def __init__(self) -> None:
        from wgshade.inputs.cache import InputCache
        from wgshade.renderer import Renderer

        self.renderer = Renderer()
        self.inputs = InputCache()
        self.lock = threading.Lock()   # a Dask worker may run tasks on several threads


_worker: _Worker | None = None
_worker_lock = threading.Lock()


def _this_worker() -> _Worker:
    global _worker
    with _worker_lock:
        if _worker is None:
            _worker = _Worker()
        return _worker


def _prepared(job: Job, worker: _Worker) -> tuple[Any, Any, dict[str, str | None]]:
    """The job's arguments, its scene (the frame it draws) and the files it was read from."""
    from wgshade.inputs.cache import files_read
    from wgshade.inputs.load import load_input

    args = parse_render(job.argv, job.name)
    with files_read() as files:
        scene = load_input(args, worker.inputs)
    return args, scene, files


def run_job(job: Job) -> JobResult:
    """Render one job in this process (a worker): its PNG bytes, or its error in one line."""
    from wgshade.inputs.load import animation_frame

    started = time.perf_counter()
    worker = _this_worker()
    with worker.lock, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = JobResult(job.name)
        try:
            args, scene, result.files = _prepared(job, worker)
            scene, peak = animation_frame(args, scene, worker.renderer, job.peak)
            image = worker.renderer.render(scene, peak=peak)
            result.sha256 = picture_checksum(image)
            result.png = encode_job_picture(image, job, result.files)
        except Exception as error:   # a job's failure is its result; the batch goes on
            result.status, result.error = "failed", _one_line(error)
        result.warnings = sorted({str(warning.message) for warning in caught})
    result.seconds = time.perf_counter() - started
    return result


def frame_peak(job: Job) -> JobResult:
    """The peak of one frame of a sequence (the first of a batch's two phases)."""
    from wgshade.inputs.load import animation

    worker = _this_worker()
    result = JobResult(job.name)
    with worker.lock, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            args, scene, _ = _prepared(job, worker)
            frames = animation(args, scene)
            assert frames is not None, "a peak task is a frame of an animation"
            scenes, frame = frames
            result.peak = worker.renderer.sequence_peak([scenes[frame]])
        except Exception as error:
            result.status, result.error = "failed", _one_line(error)
    return result


def _one_line(error: Exception) -> str:
    from wgshade.gpu.device import DeviceError

    lines = str(error).strip().splitlines()
    text = lines[0] if lines else ""
    if isinstance(error, (InputError, DeviceError)):
        return text
    return f"internal error: {type(error).__name__}: {text}"


def picture_checksum(image: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(image).tobytes()).hexdigest()


def encode_job_picture(image: np.ndarray, job: Job, files: dict[str, str | None]) -> bytes:
    """The PNG (written fast: output.FAST_PNG), with the hash of its inputs in its text
    chunk JOB_KEY."""
    from wgshade.formats.images import encode_fast_png

    return encode_fast_png(image, {JOB_KEY: json.dumps({"inputs": job.inputs_hash,
                                                        "files": files})})


def up_to_date(job: Job, digests: dict[str, str | None]) -> bool:
    """Whether the job's picture exists and was made by this command from the files as they
    are now (`digests` caches their SHA-256 across jobs)."""
    from PIL import Image

    from wgshade.inputs.cache import file_digest

    try:
        with Image.open(job.output) as picture:
            stamp = json.loads(picture.text.get(JOB_KEY, "null"))   # type: ignore[attr-defined]
    except (OSError, ValueError, SyntaxError):
        return False
    if not isinstance(stamp, dict) or stamp.get("inputs") != job.inputs_hash:
        return False
    for path, digest in dict(stamp.get("files", {})).items():
        if path not in digests:
            digests[path] = file_digest(path)
        if digests[path] != digest or digest is None:
            return False
    return True


# ----- running jobs: local worker processes or a Dask cluster


_startup_error: str | None = None   # why this worker process cannot render, if it cannot


def _start_worker(threads: int) -> None:
    global _startup_error
    os.environ.setdefault("LP_NUM_THREADS", str(threads))   # lavapipe's threads
    try:
        _this_worker()
    except Exception as error:   # no Vulkan driver, say: told by _ready, not a dead pool
        _startup_error = _one_line(error)


def _ready() -> str | None:
    return _startup_error


class WorkerError(Exception):
    """Worker processes that cannot start or cannot render at all."""


def run_local(function: Callable[[Job], JobResult], jobs: Sequence[Job], workers: int
              ) -> Iterator[JobResult]:
    """Each job's result from `workers` processes, in the order they finish. Jobs are sent
    in order, a few ahead, so a worker takes the jobs of one scene in a row.

    Where a worker dies (killed, crashed) the pool goes with it, and the jobs it had out are
    suspects: each is sent again alone, so that a death is laid at the right job's door,
    and a job that dies alone MAX_ATTEMPTS times is failed."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # lavapipe's own threads where cores are spare; where each worker has one core, none
    # (LP_NUM_THREADS=0 draws in the calling thread: 12 ms a job against 15 with one thread).
    threads = (os.cpu_count() or 1) // workers
    threads = 0 if threads <= 1 else threads
    attempts = {job.name: 0 for job in jobs}
    waiting, suspects = list(jobs), []
    while waiting or suspects:
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_start_worker, initargs=(threads,))
        running: dict[Any, Job] = {}
        lost: list[Job] = []
        try:
            try:
                problem = pool.submit(_ready).result()
            except BrokenProcessPool:
                raise WorkerError("the worker processes die as they start (a script that "
                                  "runs a batch needs if __name__ == \"__main__\":)") from None
            if problem is not None:
                raise WorkerError(problem)
            while (waiting or suspects or running) and not lost:
                if suspects and not running:
                    job = suspects.pop(0)
                    running[pool.submit(function, job)] = job
                while not suspects and waiting and len(running) < 2 * workers:
                    job = waiting.pop(0)
                    running[pool.submit(function, job)] = job
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    job = running.pop(future)
                    try:
                        yield future.result()
                    except BrokenProcessPool:
                        lost.append(job)
            lost += running.values()   # out when the pool broke: lost with it
        finally:
            pool.shutdown(wait=not lost, cancel_futures=True)
        if len(lost) == 1:
            job = lost[0]
            attempts[job.name] += 1
            if attempts[job.name] >= MAX_ATTEMPTS:
                yield JobResult(job.name, "failed", error=f"its worker process died "
                                f"{MAX_ATTEMPTS} times while rendering it")
            else:
                suspects.insert(0, job)
        else:
            suspects += lost


def run_cluster(function: Callable[[Job], JobResult], jobs: Sequence[Job], address: str
                ) -> Iterator[JobResult]:
    """Each job's result from the Dask cluster at `address`, in the order they finish. Its
    workers keep their Renderer between tasks; Dask sends again what a lost worker held."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError("--cluster needs Dask's distributed: pip install 'wgshade[cluster]'"
                         ) from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as error:
        raise InputError(f"--cluster {address}: cannot reach the scheduler ({error})") from None
    try:
        futures = client.map(function, list(jobs), pure=False,
                             key=[f"wgshade-{function.__name__}-{time.time_ns()}-{index}"
                                  for index in range(len(jobs))])
        job_of = {future.key: job for future, job in zip(futures, jobs)}
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as error:   # a worker lost more often than Dask retries
                yield JobResult(job_of[future.key].name, "failed",
                                error=f"the cluster lost it: {_one_line(error)}")
    finally:
        client.close()


# ----- a whole batch


@dataclass
class BatchSummary:
    results: list[JobResult]

    def count(self, status: str) -> int:
        return sum(result.status == status for result in self.results)

    @property
    def failed(self) -> list[JobResult]:
        return [result for result in self.results if result.status == "failed"]

    def line(self) -> str:
        return (f"{self.count('rendered')} rendered, {self.count('skipped')} up to date, "
                f"{self.count('failed')} failed")


def run_batch(manifest: str, folder: str, workers: int | None = None,
              cluster: str | None = None, progress: bool = False) -> BatchSummary:
    """Render the manifest's jobs into `folder` (results.json beside them); jobs whose
    pictures are up to date are skipped."""
    from wgshade.formats.images import write_bytes_atomically

    if not os.path.isdir(folder):
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as error:
            raise InputError(f"{folder}: cannot make the folder ({error.strerror})") from None
    jobs = read_manifest(manifest, folder)
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    previous = _previous_results(folder)
    digests: dict[str, str | None] = {}
    results: dict[str, JobResult] = {}
    todo = []
    for job in jobs:
        if up_to_date(job, digests):
            old = previous.get(job.name, {})
            results[job.name] = JobResult(job.name, "skipped", sha256=old.get("sha256"),
                                          files=old.get("files", {}))
        else:
            todo.append(job)

    def execute(function: Callable[[Job], JobResult], batch: Sequence[Job]
                ) -> Iterator[JobResult]:
        if not batch:
            return iter(())
        if cluster is not None:
            return run_cluster(function, batch, cluster)
        return run_local(function, batch, min(workers, len(batch)))

    by_name = {job.name: job for job in jobs}
    try:
        todo = _with_sequence_peaks(todo, jobs, execute, results, progress)
        for result in _progress(execute(run_job, todo), len(todo), "rendering", progress):
            if result.png is not None:
                write_bytes_atomically(by_name[result.name].output, result.png)
                result.png = None
            results[result.name] = result
    finally:   # an interrupted batch still says what it did
        ordered = [results[job.name] for job in jobs if job.name in results]
        _write_results(folder, manifest, jobs, ordered)
    return BatchSummary(ordered)


def _with_sequence_peaks(todo: list[Job], jobs: list[Job],
                         execute: Callable[..., Iterator[JobResult]],
                         results: dict[str, JobResult], progress: bool) -> list[Job]:
    """Phase one: each frame's peak, for the sequences that have frames to render; their
    largest is the sequence's divisor. A sequence with a frame that fails fails whole."""
    sequences = {job.sequence for job in todo if job.sequence is not None}
    if not sequences:
        return todo
    frames = []   # every frame of each sequence, chosen for a picture or not
    sequence_of: dict[str, str] = {}
    for sequence in sequences:
        member = next(job for job in jobs if job.sequence == sequence)
        argv = list(member.argv)
        count = int(argv[argv.index("--frames") + 1])
        for frame in range(count):
            argv[argv.index("--frame") + 1] = str(frame)
            peak_job = replace(member, name=f"{member.name}@peak{frame}", argv=tuple(argv))
            frames.append(peak_job)
            sequence_of[peak_job.name] = sequence
    peaks: dict[str, list[float]] = {sequence: [] for sequence in sequences}
    errors: dict[str, str] = {}
    for result in _progress(execute(frame_peak, frames), len(frames), "peaks", progress):
        sequence = sequence_of[result.name]
        if result.peak is None:
            errors.setdefault(sequence, str(result.error))
        else:
            peaks[sequence].append(result.peak)
    ready = []
    for job in todo:
        if job.sequence is None:
            ready.append(job)
        elif job.sequence in errors:
            results[job.name] = JobResult(job.name, "failed", error="its sequence's peak: "
                                          + errors[job.sequence])
        else:
            ready.append(replace(job, peak=max(peaks[job.sequence])))
    return ready


def _progress(results: Iterable[JobResult], total: int, label: str, shown: bool
              ) -> Iterator[JobResult]:
    if not shown or not total or not sys.stderr.isatty():
        yield from results
        return
    from tqdm import tqdm

    yield from tqdm(results, total=total, desc=label, unit="job", file=sys.stderr)


def _previous_results(folder: str) -> dict[str, dict[str, Any]]:
    try:
        with open(os.path.join(folder, RESULTS_FILE), encoding="utf-8") as stream:
            return {entry["name"]: entry for entry in json.load(stream)["jobs"]}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _write_results(folder: str, manifest: str, jobs: list[Job],
                   results: list[JobResult]) -> None:
    from wgshade.formats.images import write_bytes_atomically

    by_name = {job.name: job for job in jobs}
    entries = []
    for result in results:
        job = by_name[result.name]
        entry = {"name": job.name, "command": job.command, "argv": list(job.argv),
                 "output": job.output, "inputs": job.inputs_hash}
        entry.update({key: value for key, value in asdict(result).items()
                      if key not in ("name", "png", "peak")})
        if job.peak is not None:
            entry["sequence_peak"] = job.peak
        entries.append(entry)
    document = {"manifest": os.path.abspath(manifest), "jobs": entries}
    write_bytes_atomically(os.path.join(folder, RESULTS_FILE),
                           (json.dumps(document, indent=1) + "\n").encode())
