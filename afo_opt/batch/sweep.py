"""Expansion of a problem file's ``[sweep]`` into validated cases.

Every case is validated up front, before anything runs or is written: a sweep
value that makes a case unphysical (a speed out of range, ``lm_ref_m`` beyond
the leg's reach, a person of 3 m) makes the *problem file* bad
(:class:`~afo_opt.problem_file.ProblemFileError` naming the sweep key, the
value and the reason). Per-case failure rows are only for cases that are
valid but whose computation fails (a plan that does not converge, a walk that
falls).

A case's key is a hash of its canonical inputs: the validated scenario
(every parameter, defaults included, ``name`` excluded) and the job. Two cases
with the same physics share a key, whatever their position in the sweep, so a
rerun recognises finished work.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..problem_file import ProblemFileError, Scenario, parse_problem, read_toml

__all__ = ["Case", "Study", "expand_cases", "load_study", "study_from_dict", "case_key"]

#: Largest study one problem file may describe (every case is validated up front).
MAX_CASES = 100_000


@dataclass(frozen=True)
class Case:
    """One case of a study.

    Attributes:
        index: Position in the sweep expansion (the row order of the report).
        key: Hash of the canonical case inputs (16 hex digits).
        inputs: The swept values, validated (``{"stance.speed_mps": 0.8, ...}``).
        data: The case as a problem-file dict (no ``[sweep]``), for the worker.
        job: The job to run on it.
    """

    index: int
    key: str
    inputs: dict[str, Any]
    data: dict[str, Any]
    job: str

    def scenario(self) -> Scenario:
        """The validated scenario (rebuilt from :attr:`data`, e.g. inside a worker)."""
        return parse_problem(self.data, f"case {self.index}")


@dataclass(frozen=True)
class Study:
    """A problem file expanded into cases."""

    source: str
    name: str
    job: str
    sweep_keys: tuple[str, ...]
    mode: str
    cases: tuple[Case, ...]

    @property
    def key(self) -> str:
        """Hash of the whole study (its jobs and case keys, in order)."""
        h = hashlib.sha256("\n".join(c.key for c in self.cases).encode())
        return h.hexdigest()[:16]


def case_key(scenario: Scenario, job: str) -> str:
    """Hash of a case's canonical inputs: every scenario value (not ``name``) and the job."""
    canon = scenario.model_dump(mode="json", exclude={"name", "sweep"})
    canon["job"] = job
    text = json.dumps(canon, sort_keys=True, separators=(",", ":"))  # inf bounds as Infinity
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    section, _, field = key.partition(".")
    sub = data.setdefault(section, {})
    if not isinstance(sub, dict):
        raise ProblemFileError(f"{section}: must be a table")
    sub[field] = value


def _get_dotted(scenario: Scenario, key: str) -> Any:
    section, _, field = key.partition(".")
    value = getattr(getattr(scenario, section), field)
    return list(value) if isinstance(value, tuple) else value


def expand_cases(data: dict[str, Any], source: str = "<problem>", job: str | None = None) -> Study:
    """Validate a problem dict and expand its ``[sweep]`` into validated cases.

    Without a ``[sweep]`` the study has one case, the scenario itself.
    ``job`` overrides the file's ``job`` (e.g. for the built-in cheap jobs).

    Raises:
        ProblemFileError: the file is bad, or one case of its sweep is
            (``"<file>: sweep.<key> = <value> (case i): <key>: <reason>"``).
    """
    from .jobs import get_job

    base = parse_problem(data, source)
    job = job or base.job
    try:
        get_job(job)
    except KeyError as exc:
        raise ProblemFileError(f"{source}: job: {exc.args[0]}") from None
    raw = copy.deepcopy({k: v for k, v in data.items() if k != "sweep"})
    if base.sweep is None:
        combos: list[tuple[Any, ...]] = [()]
        keys: tuple[str, ...] = ()
        mode = "product"
    else:
        if base.sweep.n_cases > MAX_CASES:
            raise ProblemFileError(
                f"{source}: sweep: {base.sweep.n_cases} cases (limit {MAX_CASES}); split the study into several files"
            )
        keys = tuple(base.sweep.parameters)
        columns = [base.sweep.parameters[k] for k in keys]
        mode = base.sweep.mode
        combos = list(zip(*columns)) if mode == "zip" else list(itertools.product(*columns))
    cases = []
    for index, combo in enumerate(combos):
        case_data = copy.deepcopy(raw)
        for k, v in zip(keys, combo):
            _set_dotted(case_data, k, copy.deepcopy(v))
        try:
            scenario = parse_problem(case_data, source)
        except ProblemFileError as exc:
            where = ", ".join(f"sweep.{k} = {v!r}" for k, v in zip(keys, combo))
            reason = str(exc)[len(source) + 2 :]
            raise ProblemFileError(f"{source}: {where} (case {index}): {reason}") from None
        inputs = {k: _get_dotted(scenario, k) for k in keys}
        cases.append(Case(index, case_key(scenario, job), inputs, case_data, job))
    seen: dict[str, int] = {}
    for c in cases:
        if c.key in seen:
            raise ProblemFileError(
                f"{source}: sweep: cases {seen[c.key]} and {c.index} are the same case (repeated sweep value?)"
            )
        seen[c.key] = c.index
    return Study(source, base.name, job, keys, mode, tuple(cases))


def study_from_dict(data: dict[str, Any], source: str = "<problem>", job: str | None = None) -> Study:
    """Alias of :func:`expand_cases` for problems built in code."""
    return expand_cases(data, source, job)


def load_study(path: str | Path, job: str | None = None) -> Study:
    """Read a TOML problem file and expand it into validated cases (one-line errors)."""
    path = Path(path)
    return expand_cases(read_toml(path), str(path), job)
