"""The controller interface shared by every stance controller, and the reference it tracks.

State convention: ``q = (theta1, theta2)`` in rad and ``v = (dtheta1, dtheta2)``
in rad/s, as in :mod:`afo_opt.model` (the knee angle is relative; controllers
that work with the absolute thigh angle form ``theta12 = theta1 + theta2``).
Time ``t_s`` is measured from the start of the current stance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "ACTUATIONS",
    "Command",
    "Controller",
    "Reference",
    "ReferenceSample",
    "ConstantSpeedReference",
    "controller_actuation",
    "saturate",
]

#: How a controller's torques are produced (its optional ``actuation`` attribute):
#: ``"mono-bi"`` two motors ``(tau1, tau12)`` (default); ``"passive-spring"`` a motor ``tau1``
#: and the biarticular spring as ``tau12`` (never clipped; with a ``passive_torque_Nm(q, v)``
#: method the simulator applies it continuously); ``"joint"`` joint motors ``(T1, T2)``
#: (a monoarticular knee motor; limits apply to ``T1, T2``).
ACTUATIONS = ("mono-bi", "passive-spring", "joint")


@dataclass(frozen=True)
class Command:
    """One control tick's output.

    Attributes:
        tau1_Nm: Monoarticular ankle torque, in N m.
        tau12_Nm: Biarticular torque (ankle and knee together), in N m.
        saturated: Whether a torque limit clipped this command.
        info: Controller-specific diagnostics (gains used, solver status, ...).
    """

    tau1_Nm: float
    tau12_Nm: float
    saturated: bool = False
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def tau(self) -> np.ndarray:
        """``(tau1, tau12)`` as an array, in N m."""
        return np.array([self.tau1_Nm, self.tau12_Nm])


@dataclass(frozen=True)
class ReferenceSample:
    """What the stance should do at one instant, in the leg frame.

    Attributes:
        lm_m: Leg length reference, in metres.
        v_lx_mps: Radial (lengthening) velocity reference, in m/s.
        v_ly_mps: Forward tangential velocity reference, in m/s.
        a_lx_mps2: Feed-forward of ``d v_lx / dt``, in m/s^2 (0 without a plan).
        a_ly_mps2: Feed-forward of ``d v_ly / dt``, in m/s^2 (0 without a plan).
        tau_ff_Nm: Planned actuator torques ``(tau1, tau12)`` in N m, or None without a plan.
    """

    lm_m: float
    v_lx_mps: float
    v_ly_mps: float
    a_lx_mps2: float = 0.0
    a_ly_mps2: float = 0.0
    tau_ff_Nm: tuple[float, float] | None = None


@runtime_checkable
class Reference(Protocol):
    """A stance reference: ``sample(t_s)`` with ``t_s`` from the start of the stance."""

    def sample(self, t_s: float) -> ReferenceSample: ...


@dataclass(frozen=True)
class ConstantSpeedReference:
    """The paper's reference: constant leg length and forward speed, ``v_lx_ref = 0``.

    Attributes:
        lm_ref_m: Leg length, in metres.
        v_ly_ref_mps: Forward tangential hip speed, in m/s.
    """

    lm_ref_m: float
    v_ly_ref_mps: float

    def sample(self, t_s: float) -> ReferenceSample:
        return ReferenceSample(lm_m=self.lm_ref_m, v_lx_mps=0.0, v_ly_mps=self.v_ly_ref_mps)


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs of a stance controller.

    ``reset`` is called at the start of every stance (with the stance's
    initial state); ``command`` once per control tick. ``stats`` returns
    counters for the run summary (saturations, guard activations, solver
    fallbacks), all plain numbers. An optional ``actuation`` attribute (one of
    :data:`ACTUATIONS`, default ``"mono-bi"``) says which actuators the torques
    stand for.
    """

    name: str

    def reset(self, q: np.ndarray, v: np.ndarray) -> None: ...

    def command(self, t_s: float, q: np.ndarray, v: np.ndarray) -> Command: ...

    def stats(self) -> dict[str, float]: ...


def controller_actuation(controller: object) -> str:
    """The controller's :data:`ACTUATIONS` entry (``"mono-bi"`` when it declares none)."""
    actuation = getattr(controller, "actuation", "mono-bi")
    if actuation not in ACTUATIONS:
        raise ValueError(f"controller actuation: expected one of {ACTUATIONS}, got {actuation!r}")
    return actuation


def saturate(tau1_Nm: float, tau12_Nm: float, limit_Nm: float | None) -> tuple[float, float, bool]:
    """Clip each actuator torque to ``[-limit, limit]`` N m (no limit when None).

    Returns the clipped ``(tau1, tau12)`` and whether anything was clipped.
    """
    if limit_Nm is None:
        return tau1_Nm, tau12_Nm, False
    c1 = min(max(tau1_Nm, -limit_Nm), limit_Nm)
    c12 = min(max(tau12_Nm, -limit_Nm), limit_Nm)
    return c1, c12, (c1 != tau1_Nm) or (c12 != tau12_Nm)
