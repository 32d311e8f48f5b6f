"""Plots: PNG files from trajectories and from CSVs read back (headless Agg backend)."""

from __future__ import annotations

import numpy as np

from afo_opt import plots
from afo_opt.controllers.base import ConstantSpeedReference
from afo_opt.controllers.pd import LegPDController
from afo_opt.results import read_csv_columns
from afo_opt.simulate import simulate_stance
from afo_opt.walking import WalkOptions, simulate_walk

REF = ConstantSpeedReference(0.78, 1.0)
PNG = b"\x89PNG\r\n\x1a\n"


def test_standard_plots_and_overlay(tmp_path, paper_model):
    tr = simulate_stance(paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0, 0], reference=REF,
                         max_duration_s=0.2)  # fmt: skip
    paths = plots.standard_plots(tr, tmp_path, "pd", label="pd")
    assert len(paths) == 6 and all(p.read_bytes()[:8] == PNG for p in paths)
    csv, _ = tr.write(tmp_path, "pd")
    back = read_csv_columns(csv)
    p = plots.time_series([tr, back], tmp_path / "overlay.png", [("v_ly_mps", "v_ly")], ylabel="m/s",
                          overlay_labels=["live", "csv"], reference=("v_ly_ref_mps", "ref"))  # fmt: skip
    assert p.read_bytes()[:8] == PNG
    assert not list(tmp_path.glob(".*.png"))  # no temporary files left behind


def test_paper_figures_from_columns(tmp_path, paper_model):
    a = simulate_stance(paper_model, LegPDController(paper_model, REF), [1.8, 0.4], [0, 0], reference=REF)
    w = simulate_walk(paper_model, LegPDController(paper_model, REF), WalkOptions(steps=2), reference=REF)
    figs = plots.paper_stance_figures(a, a.columns, tmp_path) + plots.paper_walk_figures(w, tmp_path)
    assert len(figs) == 11 and all(f.stat().st_size > 5000 for f in figs)
    assert np.all(np.isfinite(w.columns["hip_x_m"]))
