"""Figures of simulated stances and walks (matplotlib, Agg backend: no screen needed).

Every function takes :class:`~afo_opt.simulate.Trajectory` objects or plain
column mappings (e.g. a CSV read back by :func:`afo_opt.results.read_csv_columns`),
one or several (overlays, or the paper's "(a) without / (b) with passive
element" panels), and writes one PNG, returning its path. Titles carry the
paper's figure numbers where they reproduce one; axes carry units.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

__all__ = [
    "columns_of",
    "stick_diagram",
    "time_series",
    "paper_stance_figures",
    "paper_walk_figures",
    "standard_plots",
]

Cols = Mapping[str, np.ndarray]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def columns_of(x: Any) -> Cols:
    """The column mapping of a Trajectory (``.columns``) or of a mapping itself."""
    return x.columns if hasattr(x, "columns") else x


def _save(fig, path: str | Path) -> Path:
    """Save atomically (temporary file in the same directory, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        _plt().close(fig)
    return path


def _step_boundaries(ax, c: Cols) -> None:
    """Dotted vertical lines at the leg changes of a walk."""
    if "step" not in c:
        return
    step = np.asarray(c["step"])
    idx = np.nonzero(np.diff(step) != 0)[0]
    for i in idx:
        ax.axvline(float(c["t_s"][i]), color="0.75", lw=0.7, ls=":", zorder=0)


def _draw_sticks(ax, c: Cols, l_m: float, every_s: float, title: str) -> None:
    t = np.asarray(c["t_s"], float)
    th1 = np.asarray(c["theta1_rad"], float)
    foot = np.asarray(c["foot_x_m"], float) if "foot_x_m" in c else np.zeros_like(t)
    hx, hy = np.asarray(c["hip_x_m"], float), np.asarray(c["hip_y_m"], float)
    kx, ky = foot + l_m * np.cos(th1), l_m * np.sin(th1)
    picks, next_t = [], -np.inf
    for i, ti in enumerate(t):
        if ti >= next_t - 1e-12:
            picks.append(i)
            next_t = ti + every_s
    if len(t) and picks[-1] != len(t) - 1:
        picks.append(len(t) - 1)
    cmap = _plt().get_cmap("viridis")
    for n, i in enumerate(picks):
        col = cmap(n / max(1, len(picks) - 1))
        ax.plot([foot[i], kx[i], hx[i]], [0.0, ky[i], hy[i]], "-", color=col, lw=1.2)
        ax.plot([hx[i]], [hy[i]], "o", color=col, ms=4)
    ax.plot(hx, hy, "-", color="crimson", lw=1.0, label="hip path")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower right", fontsize=8)


def stick_diagram(
    trajs: Any | Sequence[Any], path: str | Path, *, l_m: float = 0.4, every_s: float = 0.05,
    titles: Sequence[str] | None = None, suptitle: str = "Stick diagram of the supporting leg",
) -> Path:
    """Leg drawn every ``every_s`` seconds (colour = time), one panel per trajectory."""
    items = _as_list(trajs)
    plt = _plt()
    if len(items) > 1:
        size = (5.0 * len(items), 4.2)
    else:  # a walk is wide: scale the figure with the distance covered
        c0 = columns_of(items[0])
        span = float(np.ptp(np.asarray(c0["hip_x_m"], float))) if len(c0["t_s"]) else 1.0
        size = (min(18.0, max(6.5, 2.0 + 3.5 * span)), 3.6 if span > 1.0 else 4.2)
    fig, axes = plt.subplots(1, len(items), figsize=size, squeeze=False)
    for k, (ax, item) in enumerate(zip(axes[0], items)):
        c = columns_of(item)
        _draw_sticks(ax, c, l_m, every_s, titles[k] if titles else "")
    fig.suptitle(suptitle + f" (every {every_s * 1000:.0f} ms, dark = early)")
    return _save(fig, path)


def _as_list(x: Any) -> list:
    if hasattr(x, "columns") or isinstance(x, Mapping):
        return [x]
    return list(x)


def time_series(
    panels: Sequence[Any] | Any, path: str | Path, series: Sequence[tuple[str, str]], *, ylabel: str,
    titles: Sequence[str] | None = None, suptitle: str = "", reference: tuple[str, str] | None = None,
    overlay_labels: Sequence[str] | None = None, sharey: bool = True,
) -> Path:
    """One panel per trajectory (or one overlaid panel with ``overlay_labels``), curves ``(column, label)``.

    ``reference``: a ``(column, label)`` drawn dashed (e.g. ``("lm_ref_m", "lm_ref")``) when present.
    """
    items = _as_list(panels)
    plt = _plt()
    if overlay_labels is not None:
        fig, ax = plt.subplots(figsize=(7.5, 3.8))
        for item, lab in zip(items, overlay_labels):
            c = columns_of(item)
            for col, name in series:
                ax.plot(c["t_s"], c[col], lw=1.3, label=f"{name} ({lab})" if len(series) > 1 else lab)
        if reference is not None and reference[0] in columns_of(items[0]):
            c = columns_of(items[0])
            ax.plot(c["t_s"], c[reference[0]], "k--", lw=1.0, label=reference[1])
        _finish(ax, ylabel, titles[0] if titles else "")
        _step_boundaries(ax, columns_of(items[0]))
    else:
        fig, axes = plt.subplots(1, len(items), figsize=(5.6 * len(items) if len(items) > 1 else 7.5, 3.8),
                                 squeeze=False, sharey=sharey)  # fmt: skip
        for k, (ax, item) in enumerate(zip(axes[0], items)):
            c = columns_of(item)
            for col, name in series:
                ax.plot(c["t_s"], c[col], lw=1.3, label=name)
            if reference is not None and reference[0] in c:
                ax.plot(c["t_s"], c[reference[0]], "k--", lw=1.0, label=reference[1])
            _step_boundaries(ax, c)
            _finish(ax, ylabel if k == 0 else "", titles[k] if titles else "")
    if suptitle:
        fig.suptitle(suptitle)
    return _save(fig, path)


def _finish(ax, ylabel: str, title: str) -> None:
    ax.set_xlabel("time [s]")
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=8, loc="best")


_AB = ("(a) W/O passive element", "(b) W passive element")


def paper_stance_figures(without: Any, with_passive: Any, out_dir: str | Path, *, l_m: float = 0.4) -> list[Path]:
    """Fig 6-11 of the paper: stance without (a) and with (b) the passive biarticular element."""
    out_dir = Path(out_dir)
    pair = [without, with_passive]
    return [
        stick_diagram(pair, out_dir / "fig06_stick.png", l_m=l_m, titles=_AB,
                      suptitle="Fig. 6: stick diagram of the supporting leg"),
        time_series(pair, out_dir / "fig07_joint_angles.png", [("theta1_rad", "theta1"), ("theta12_rad", "theta12")],
                    ylabel="angle [rad]", titles=_AB, suptitle="Fig. 7: joint angles theta1, theta12"),
        time_series(pair, out_dir / "fig08_leg_length.png", [("lm_m", "lm")], ylabel="leg length [m]", titles=_AB,
                    suptitle="Fig. 8: leg length lm", reference=("lm_ref_m", "lm_ref")),
        time_series(pair, out_dir / "fig09_v_lx.png", [("v_lx_mps", "v_lx")], ylabel="velocity [m/s]", titles=_AB,
                    suptitle="Fig. 9: radial velocity of the COM v_lx", reference=("v_lx_ref_mps", "v_lx_ref")),
        time_series(pair, out_dir / "fig10_v_ly.png", [("v_ly_mps", "v_ly")], ylabel="velocity [m/s]", titles=_AB,
                    suptitle="Fig. 10: forward velocity of the COM v_ly", reference=("v_ly_ref_mps", "v_ly_ref")),
        time_series(pair, out_dir / "fig11_leg_forces.png", [("f_lx_N", "f_lx"), ("f_ly_N", "f_ly")],
                    ylabel="force [N]", titles=_AB, suptitle="Fig. 11: input forces f_lx, f_ly in the leg frame",
                    sharey=False),
    ]  # fmt: skip


def paper_walk_figures(walk: Any, out_dir: str | Path, *, l_m: float = 0.4) -> list[Path]:
    """Fig 14-17 of the paper: walking with leg changes (dotted lines) and the passive element."""
    out_dir = Path(out_dir)
    return [
        time_series(walk, out_dir / "fig14_leg_length.png", [("lm_m", "lm")], ylabel="leg length [m]",
                    suptitle="Fig. 14: leg length lm while walking", reference=("lm_ref_m", "lm_ref")),
        time_series(walk, out_dir / "fig15_joint_angles.png", [("theta1_rad", "theta1"), ("theta12_rad", "theta12")],
                    ylabel="angle [rad]", suptitle="Fig. 15: joint angles theta1, theta12 while walking"),
        time_series(walk, out_dir / "fig16_velocities.png", [("v_lx_mps", "v_lx"), ("v_ly_mps", "v_ly")],
                    ylabel="velocity [m/s]", suptitle="Fig. 16: COM velocity v_lx, v_ly while walking",
                    reference=("v_ly_ref_mps", "v_ly_ref")),
        _fig17(walk, out_dir / "fig17_forces_torques.png"),
        stick_diagram(walk, out_dir / "walk_stick.png", l_m=l_m, every_s=0.1,
                      suptitle="Walking: stick diagram of the stance legs"),
    ]  # fmt: skip


def _fig17(walk: Any, path: Path) -> Path:
    c = columns_of(walk)
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(12.0, 3.8))
    a.plot(c["t_s"], c["f_lx_N"], lw=1.2, label="f_lx")
    a.plot(c["t_s"], c["f_ly_N"], lw=1.2, label="f_ly")
    _finish(a, "force [N]", "(a) input forces f_lx, f_ly")
    b.plot(c["t_s"], c["tau1_Nm"], lw=1.2, label="tau1 (ankle motor)")
    b.plot(c["t_s"], c["tau12_Nm"], lw=1.2, label="tau12 (biarticular)")
    _finish(b, "torque [N m]", "(b) input torques tau1, tau12")
    for ax in (a, b):
        _step_boundaries(ax, c)
    fig.suptitle("Fig. 17: input forces and torques in the leg coordinate while walking")
    return _save(fig, path)


def standard_plots(traj: Any, out_dir: str | Path, stem: str, *, l_m: float = 0.4, label: str = "") -> list[Path]:
    """The figures `afo-opt simulate` writes: stick diagram, angles, leg length, velocities, forces, torques."""
    out_dir = Path(out_dir)
    name = f" ({label})" if label else ""
    c = columns_of(traj)
    walk = "step" in c and len(c["step"]) and int(np.max(c["step"])) > 0
    return [
        stick_diagram(traj, out_dir / f"{stem}_stick.png", l_m=l_m, every_s=0.1 if walk else 0.05,
                      suptitle=f"Stick diagram{name}"),
        time_series(traj, out_dir / f"{stem}_joint_angles.png", [("theta1_rad", "theta1"), ("theta12_rad", "theta12")],
                    ylabel="angle [rad]", suptitle=f"Joint angles{name}"),
        time_series(traj, out_dir / f"{stem}_leg_length.png", [("lm_m", "lm")], ylabel="leg length [m]",
                    suptitle=f"Leg length{name}", reference=("lm_ref_m", "lm_ref")),
        time_series(traj, out_dir / f"{stem}_velocities.png", [("v_lx_mps", "v_lx"), ("v_ly_mps", "v_ly")],
                    ylabel="velocity [m/s]", suptitle=f"Leg-frame hip velocity{name}",
                    reference=("v_ly_ref_mps", "v_ly_ref")),
        time_series(traj, out_dir / f"{stem}_leg_forces.png", [("f_lx_N", "f_lx"), ("f_ly_N", "f_ly")],
                    ylabel="force [N]", suptitle=f"Leg-frame forces{name}"),
        time_series(traj, out_dir / f"{stem}_torques.png", [("tau1_Nm", "tau1"), ("tau12_Nm", "tau12")],
                    ylabel="torque [N m]", suptitle=f"Actuator torques{name}"),
    ]  # fmt: skip


#: The configuration of the paper reproduction (see docs/simulation.md for why).
PAPER_WALK_THETA12_0_RAD = 1.72
PAPER_WALK_STEP_ANGLE_RAD = 0.8
PAPER_WALK_FIXED_POINT = "pendulum"


def reproduce_paper(out_dir: str | Path, *, steps: int = 10) -> dict[str, Any]:
    """Simulate the paper's runs, write each as CSV + JSON, and draw Fig 6-11 and 14-17 from those CSVs.

    Runs: the PD stance (``stance_pd``), the passive stance with ``K_fix = 550``
    and the default ``theta12_0`` (``stance_passive``), and a ``steps``-step walk
    with the passive element (``walk_passive``: ``K_fix = 550``,
    ``theta12_0 = PAPER_WALK_THETA12_0_RAD``, nominal step angle
    ``PAPER_WALK_STEP_ANGLE_RAD``, the free pendulum's fixed point). Returns a
    JSON-able index: per run its status and files, and the figure paths.
    """
    from .problem_file import Scenario
    from .results import read_csv_columns
    from .walking import simulate_scenario

    out_dir = Path(out_dir)
    runs = {
        "stance_pd": (Scenario(), "pd", 1),
        "stance_passive": (Scenario(), "passive", 1),
        "walk_passive": (
            Scenario(
                controller={"theta12_0_rad": PAPER_WALK_THETA12_0_RAD, "K_fix_Nmprad": 550.0},
                walk={"step_angle_rad": PAPER_WALK_STEP_ANGLE_RAD, "fixed_point": PAPER_WALK_FIXED_POINT},
            ),
            "passive",
            steps,
        ),
    }
    index: dict[str, Any] = {"runs": {}, "figures": []}
    cols: dict[str, Cols] = {}
    l_m = Scenario().leg_params().l_m
    for name, (scenario, kind, n) in runs.items():
        traj = simulate_scenario(scenario, kind, n)
        csv_path, json_path = traj.write(out_dir, name)
        index["runs"][name] = {"status": traj.status, "success": traj.success, "message": traj.message,
                               "csv": str(csv_path), "json": str(json_path)}  # fmt: skip
        cols[name] = read_csv_columns(csv_path)  # the figures are drawn from the CSVs as written
    figs = paper_stance_figures(cols["stance_pd"], cols["stance_passive"], out_dir, l_m=l_m)
    figs += paper_walk_figures(cols["walk_passive"], out_dir, l_m=l_m)
    index["figures"] = [str(p) for p in figs]
    return index
