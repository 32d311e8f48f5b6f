"""Time-series tables with the CONVENTIONS.md columns, and atomic CSV/JSON files.

One function, :func:`time_series_columns`, turns states and torques into every
column a user sees (leg-frame quantities, world hip position, ground reaction),
so simulations and plans report the same quantities computed the same way.
Files are written atomically (temporary file, then rename): a reader never sees
a half-written CSV, and an interrupted run leaves the previous file intact.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import leg_coords as lc
from .model import LegModel
from .params import S_ACT

__all__ = [
    "TIME_SERIES_COLUMNS",
    "time_series_columns",
    "write_csv_atomic",
    "read_csv_columns",
    "write_json_atomic",
    "write_text_atomic",
    "publish_atomic",
]

#: Columns of every time-series CSV, in order (CONVENTIONS.md); extra columns follow.
TIME_SERIES_COLUMNS: tuple[str, ...] = (
    "t_s", "step", "theta1_rad", "theta2_rad", "theta12_rad", "dtheta1_radps", "dtheta12_radps",
    "lm_m", "alpha_rad", "v_lx_mps", "v_ly_mps", "hip_x_m", "hip_y_m", "f_lx_N", "f_ly_N",
    "tau1_Nm", "tau12_Nm", "T1_Nm", "T2_Nm", "grf_x_N", "grf_y_N",
)  # fmt: skip


def time_series_columns(
    model: LegModel,
    t_s: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    tau_Nm: np.ndarray,
    step: np.ndarray | None = None,
    foot_x_m: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """All CONVENTIONS.md columns from samples of the state and actuator torques.

    Args:
        model: The leg (its Pinocchio model gives the accelerations and ground reaction).
        t_s: Sample times, shape ``(N,)``, in seconds.
        q: ``(theta1, theta2)`` per sample, shape ``(N, 2)``, rad.
        v: ``(dtheta1, dtheta2)`` per sample, shape ``(N, 2)``, rad/s.
        tau_Nm: ``(tau1, tau12)`` applied at each sample, shape ``(N, 2)``, N m.
        step: Step index per sample (0-based); zeros when None.
        foot_x_m: World ``x`` of the stance ankle per sample (it moves at each
            leg change); zeros when None. ``hip_x_m`` adds it, so it keeps
            increasing over a walk.

    The leg-frame force ``(f_lx, f_ly)`` is the one equivalent to the applied
    torques by statics (eq 6), NaN where the knee is straight.
    """
    t_s = np.asarray(t_s, dtype=float)
    q = np.asarray(q, dtype=float).reshape(-1, 2)
    v = np.asarray(v, dtype=float).reshape(-1, 2)
    tau = np.asarray(tau_Nm, dtype=float).reshape(-1, 2)
    n = t_s.shape[0]
    l = model.params.l_m
    step = np.zeros(n, dtype=int) if step is None else np.asarray(step, dtype=int)
    foot_x = np.zeros(n) if foot_x_m is None else np.asarray(foot_x_m, dtype=float)

    theta1, theta2 = q[:, 0], q[:, 1]
    dtheta1 = v[:, 0]
    dtheta12 = v[:, 0] + v[:, 1]
    thetam = 0.5 * theta2
    s, c = np.sin(thetam), np.cos(thetam)
    T = tau @ S_ACT.T
    with np.errstate(divide="ignore", invalid="ignore"):
        f_lx = np.where(np.abs(np.sin(theta2)) < lc.SINGULAR_TOL, np.nan, (tau[:, 0] - tau[:, 1]) / (2 * l * s))
        f_ly = np.where(np.abs(np.sin(theta2)) < lc.SINGULAR_TOL, np.nan, -(tau[:, 0] + tau[:, 1]) / (2 * l * c))
    grf = np.empty((n, 2))
    for k in range(n):
        a = model.forward_dynamics(q[k], v[k], tau[k])
        grf[k] = model.ground_reaction_N(q[k], v[k], a)
    return {
        "t_s": t_s,
        "step": step,
        "theta1_rad": theta1,
        "theta2_rad": theta2,
        "theta12_rad": theta1 + theta2,
        "dtheta1_radps": dtheta1,
        "dtheta12_radps": dtheta12,
        "lm_m": 2 * l * c,
        "alpha_rad": theta1 + thetam,
        "v_lx_mps": l * s * (dtheta1 - dtheta12),
        "v_ly_mps": -l * c * (dtheta1 + dtheta12),
        "hip_x_m": foot_x + l * (np.cos(theta1) + np.cos(theta1 + theta2)),
        "hip_y_m": l * (np.sin(theta1) + np.sin(theta1 + theta2)),
        "f_lx_N": f_lx,
        "f_ly_N": f_ly,
        "tau1_Nm": tau[:, 0],
        "tau12_Nm": tau[:, 1],
        "T1_Nm": T[:, 0],
        "T2_Nm": T[:, 1],
        "grf_x_N": grf[:, 0],
        "grf_y_N": grf[:, 1],
    }


def _fmt(x: Any) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "1" if x else "0"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        # repr round-trips exactly, so a CSV reread gives the same numbers.
        return repr(float(x)) if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))
    return str(x)


def _file_mode() -> int:
    """Permissions a plain ``open()`` would give a new file (0666 less the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def publish_atomic(tmp: str | Path, path: str | Path) -> Path:
    """Rename a finished same-directory temporary file over ``path``, with ordinary permissions.

    ``tempfile.mkstemp`` creates files readable by their owner only; results are
    meant to be shared (a lab folder), so they get the mode ``open()`` would give.
    """
    os.chmod(tmp, _file_mode())
    os.replace(tmp, path)
    return Path(path)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (same-directory temporary file, fsync, rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        publish_atomic(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def write_csv_atomic(
    path: str | Path, columns: Mapping[str, Sequence[Any] | np.ndarray], order: Sequence[str] | None = None
) -> Path:
    """Write equal-length columns as a CSV with a header row, atomically.

    ``order`` puts those columns first (e.g. :data:`TIME_SERIES_COLUMNS`); the
    rest follow in their mapping order.
    """
    names = list(order or [])
    names = [n for n in names if n in columns] + [n for n in columns if n not in names]
    lengths = {len(columns[n]) for n in names}
    if len(lengths) > 1:
        raise ValueError(f"columns of unequal length: { {n: len(columns[n]) for n in names} }")
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    rows = zip(*(columns[n] for n in names)) if names else []
    for row in rows:
        writer.writerow([_fmt(x) for x in row])
    return write_text_atomic(path, buf.getvalue())


def read_csv_columns(path: str | Path) -> dict[str, np.ndarray]:
    """Read a numeric CSV written by :func:`write_csv_atomic` back into float columns."""
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = [r for r in reader]
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        col = [r[i] for r in rows]
        try:
            out[name] = np.array([float(x) for x in col])
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json_atomic(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as indented JSON atomically (non-finite floats become null)."""
    return write_text_atomic(path, json.dumps(_jsonable(obj), indent=2, sort_keys=False) + "\n")
