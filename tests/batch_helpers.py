"""Job functions for the batch tests' worker processes (importable by spawned children)."""

from __future__ import annotations

import os

from wgshade.batch.jobs import Job, JobResult, run_job


def dies_once(job: Job) -> JobResult:
    """Kills its worker the first time it sees a job named die-*, then renders as usual.
    The marker file beside the job's picture says it has died already."""
    marker = job.output + ".died"
    if job.name.startswith("die") and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(9)
    return run_job(job)


def always_dies(job: Job) -> JobResult:
    if job.name.startswith("die"):
        os._exit(9)
    return run_job(job)
