"""Batch studies: a problem file's ``[sweep]`` -> cases -> one resumable CSV report.

- :mod:`.sweep`: expansion of ``[sweep]`` into validated, hashed cases.
- :mod:`.jobs`: the job registry (``simulate``, ``plan``, ``compare``, ``statics``, ``drop``).
- :mod:`.store`: the atomic, resumable ``results.csv``.
- :mod:`.runner`: local process pool or Dask cluster.

See ``docs/batch.md``.
"""

from .jobs import JOBS, get_job, job_names, register_job
from .runner import BatchError, StudyRun, run_case, run_study
from .store import CaseResult, ReportStore, StoreError
from .sweep import Case, Study, expand_cases, load_study

__all__ = [
    "JOBS",
    "get_job",
    "job_names",
    "register_job",
    "BatchError",
    "StudyRun",
    "run_case",
    "run_study",
    "CaseResult",
    "ReportStore",
    "StoreError",
    "Case",
    "Study",
    "expand_cases",
    "load_study",
]
