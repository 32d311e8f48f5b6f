"""Code generation: the JIT-compiled, disk-cached solver gives the same plan as the SX one."""

from __future__ import annotations

import pytest

from afo_opt.planning import PlanOptions, clear_cache, plan_stance
from afo_opt.planning.problems import cache_dir


def test_codegen_matches_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("AFO_OPT_CACHE", str(tmp_path / "cache"))
    assert cache_dir() == tmp_path / "cache"
    base = PlanOptions(intervals=3, transcription="trapezoidal", friction_mu=None, unilateral=False,
                       leg_length_bounds_frac=None, hip_min_y_m=None, knee_bounds_rad=(-3.0, 3.0))  # fmt: skip
    ref = plan_stance(options=base)
    cg = plan_stance(options=PlanOptions(**{**base.__dict__, "codegen": True}))
    files = list((tmp_path / "cache").glob("plan-ipopt-*.casadi"))
    assert len(files) == 1
    clear_cache()  # a new process would find only the file on disk
    again = plan_stance(options=PlanOptions(**{**base.__dict__, "codegen": True}))
    for p in (cg, again):
        assert p.success
        assert p.objective == pytest.approx(ref.objective, rel=1e-10)
    assert list((tmp_path / "cache").glob("plan-ipopt-*.casadi")) == files


def test_codegen_leaves_the_working_directory_clean(tmp_path, monkeypatch):
    monkeypatch.setenv("AFO_OPT_CACHE", str(tmp_path / "cache"))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    opts = PlanOptions(intervals=2, transcription="trapezoidal", friction_mu=None, unilateral=False,
                       leg_length_bounds_frac=None, hip_min_y_m=None, codegen=True, w12=2.0)  # fmt: skip
    assert plan_stance(options=opts).success
    clear_cache()
    assert plan_stance(options=opts).success
    assert list(work.iterdir()) == []
