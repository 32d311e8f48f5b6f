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

from .results import publish_atomic

__all__ = [
    "columns_of",
    "stick_diagram",
    "time_series",
    "paper_stance_figures",
    "paper_walk_figures",
    "standard_plots",
    "compare_overlays",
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
        publish_atomic(tmp, path)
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


def compare_overlays(comparison: Any, out_dir: str | Path) -> dict[str, Path]:
    """Overlays of every variant that ran: ``v_ly``, leg length, torques and the hip path (PNG)."""
    plt = _plt()
    ran = [r for r in comparison.results if r.trajectory is not None and r.trajectory.n_samples > 1]
    if not ran:
        return {}
    sc = comparison.scenario
    out_dir = Path(out_dir)
    title = f"{sc.name}: {sc.walk.steps} steps at {sc.stance.speed_mps:g} m/s"
    if sc.stance.torque_limit_Nm is not None:
        title += f", |tau| <= {sc.stance.torque_limit_Nm:g} N m"
    written: dict[str, Path] = {}

    def label(r: Any) -> str:
        return r.name if r.success else f"{r.name} ({r.metrics.status})"

    def single(name: str, column: str, ylabel: str, ref: float | None) -> None:
        fig, ax = plt.subplots(figsize=(8.5, 3.8))
        for r in ran:
            c = r.trajectory.columns
            ax.plot(c["t_s"], c[column], lw=1.2, label=label(r))
        if ref is not None:
            ax.axhline(ref, color="k", ls="--", lw=0.9, label="reference")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=3)
        written[f"compare_{name}.png"] = _save(fig, out_dir / f"compare_{name}.png")

    single("v_ly", "v_ly_mps", "forward hip speed v_ly [m/s]", sc.stance.speed_mps)
    single("leg_length", "lm_m", "leg length lm [m]", sc.leg_params().lm_ref_m)

    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6.0), sharex=True)
    for r in ran:
        c = r.trajectory.columns
        axes[0].plot(c["t_s"], c["tau1_Nm"], lw=1.0, label=label(r))
        axes[1].plot(c["t_s"], c["tau12_Nm"], lw=1.0, label=label(r))
    lim = sc.stance.torque_limit_Nm
    for ax, name in zip(axes, ("tau1 (monoarticular ankle) [N m]", "tau12 (biarticular; spring in\nthe passive variants, unlimited) [N m]")):
        if lim is not None:
            ax.axhline(lim, color="k", ls=":", lw=0.8)
            ax.axhline(-lim, color="k", ls=":", lw=0.8)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(fontsize=8, ncol=3)
    axes[1].set_xlabel("time [s]")
    written["compare_torques.png"] = _save(fig, out_dir / "compare_torques.png")

    fig, ax = plt.subplots(figsize=(8.5, 3.2))
    for r in ran:
        c = r.trajectory.columns
        ax.plot(c["hip_x_m"], c["hip_y_m"], lw=1.2, label=label(r))
    ax.set_xlabel("hip x (world) [m]")
    ax.set_ylabel("hip y [m]")
    ax.set_title(f"Hip path: {title}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    written["compare_hip_path.png"] = _save(fig, out_dir / "compare_hip_path.png")
    return written
