"""Physical parameters of the Mono-Bi leg and the actuation map (eq 1-2).

Frames and signs follow ``docs/conventions.md`` (CONVENTIONS.md of the project):
``x`` forward, ``y`` up, angles counter-clockwise from ``+x``, the stance ankle
``J1`` at the origin. Link 1 is the shank (ankle to knee), link 2 the thigh
(knee to hip ``P``), and the upper body is a point mass ``m0`` at ``P``.

The paper's Table I gives masses, lengths and inertias but not where each
link's centre of mass is: we take it mid-link (``com1_frac = com2_frac = 0.5``)
and read ``I1, I2`` as inertias about each link's own centre of mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

__all__ = [
    "ParameterError",
    "LegParameters",
    "joint_torques_from_actuators",
    "actuators_from_joint_torques",
    "S_ACT",
]


class ParameterError(ValueError):
    """A parameter with no physical meaning (names the parameter and why)."""


@dataclass(frozen=True)
class LegParameters:
    """Mono-Bi leg of the paper (Table I defaults), SI units.

    Attributes:
        m0_kg: Point mass of the upper body at the hip ``P``, in kilograms.
        m1_kg: Shank mass, in kilograms.
        m2_kg: Thigh mass, in kilograms.
        l1_m: Shank length (ankle to knee), in metres.
        l2_m: Thigh length (knee to hip), in metres. The leg coordinates
            (eq 3-8) need ``l1_m == l2_m``.
        I1_kgm2: Shank inertia about its own centre of mass, in kg m^2.
        I2_kgm2: Thigh inertia about its own centre of mass, in kg m^2.
        com1_frac: Shank centre of mass, as a fraction of ``l1_m`` from the
            ankle (not in the paper; 0.5 = mid-link).
        com2_frac: Thigh centre of mass, as a fraction of ``l2_m`` from the
            knee (not in the paper; 0.5 = mid-link).
        g_mps2: Gravitational acceleration along ``-y``, in m/s^2.
        lm_ref_m: Reference leg length (ankle to hip), in metres.
    """

    m0_kg: float = 50.0
    m1_kg: float = 1.8
    m2_kg: float = 3.6
    l1_m: float = 0.4
    l2_m: float = 0.4
    I1_kgm2: float = 0.217
    I2_kgm2: float = 0.434
    com1_frac: float = 0.5
    com2_frac: float = 0.5
    g_mps2: float = 9.8
    lm_ref_m: float = 0.78

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"{f.name}: must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"{f.name}: must be finite, got {value!r}")
            # Normalise ints so that equal parameters hash and print equally.
            object.__setattr__(self, f.name, float(value))
        for name in ("m0_kg", "m1_kg", "m2_kg", "l1_m", "l2_m", "I1_kgm2", "I2_kgm2"):
            if getattr(self, name) <= 0.0:
                raise ParameterError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        for name in ("com1_frac", "com2_frac"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ParameterError(f"{name}: must lie in [0, 1], got {getattr(self, name)!r}")
        if self.g_mps2 < 0.0:
            raise ParameterError(f"g_mps2: must be >= 0, got {self.g_mps2!r}")
        if not math.isclose(self.l1_m, self.l2_m, rel_tol=1e-12, abs_tol=0.0):
            raise ParameterError(
                f"l2_m: the leg coordinates (eq 3-8) need l1_m == l2_m, got {self.l1_m!r} and {self.l2_m!r}"
            )
        reach = self.l1_m + self.l2_m
        if not 0.0 < self.lm_ref_m < reach:
            raise ParameterError(
                f"lm_ref_m: must lie in (0, {reach:g}) m (the leg's reach, straight knee excluded), "
                f"got {self.lm_ref_m!r}"
            )

    @property
    def l_m(self) -> float:
        """Common link length ``l = l1 = l2`` of the leg coordinates, in metres."""
        return self.l1_m

    @property
    def total_mass_kg(self) -> float:
        """Mass of the whole model (upper body and both links), in kilograms."""
        return self.m0_kg + self.m1_kg + self.m2_kg

    def with_(self, **changes: float) -> "LegParameters":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


# Selection matrix of eq 1-2 with tau2 = 0: (T1, T2) = S_ACT @ (tau1, tau12).
S_ACT = np.array([[1.0, 1.0], [0.0, 1.0]])


def joint_torques_from_actuators(tau1_Nm: float, tau12_Nm: float) -> np.ndarray:
    """Joint torques ``(T1, T2)`` from the Mono-Bi actuators (eq 1-2, ``tau2 = 0``).

    ``T1 = tau1 + tau12`` at the ankle and ``T2 = tau12`` at the knee, in N m.
    """
    return np.array([tau1_Nm + tau12_Nm, tau12_Nm])


def actuators_from_joint_torques(T1_Nm: float, T2_Nm: float) -> np.ndarray:
    """Mono-Bi actuator torques ``(tau1, tau12)`` that produce ``(T1, T2)``, in N m.

    The inverse of :func:`joint_torques_from_actuators`: with ``tau2 = 0`` the
    map is square and invertible, ``tau12 = T2`` and ``tau1 = T1 - T2``.
    """
    return np.array([T1_Nm - T2_Nm, T2_Nm])
