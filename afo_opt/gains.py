"""Gains by pole assignment: the stance PD law (eq 16) and the step-to-step law (eq 20)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PDGains", "pd_gains_from_pole", "StepGains", "step_gains_from_poles"]


@dataclass(frozen=True)
class PDGains:
    """Leg-frame PD gains of eq 9-10.

    Attributes:
        Kp_Npm: Leg-length stiffness ``Kp``, in N/m.
        Kdx_Nspm: Radial velocity gain ``Kdx``, in N s/m.
        Kdy_Nspm: Tangential velocity gain ``Kdy``, in N s/m.
    """

    Kp_Npm: float
    Kdx_Nspm: float
    Kdy_Nspm: float


def pd_gains_from_pole(omega_radps: float, mass_kg: float) -> PDGains:
    """PD gains placing a double pole at ``-omega`` for the plant ``1/(M s^2)`` (eq 16).

    ``M s^2 + Kd s + Kp = M (s + omega)^2`` gives ``Kp = M omega^2`` and
    ``Kd = 2 M omega``; the paper uses the same ``Kd`` on both axes and
    ``M = m0`` (the upper body's mass).
    """
    if not (math.isfinite(omega_radps) and omega_radps > 0.0):
        raise ValueError(f"omega: the pole must be a positive finite rate in rad/s, got {omega_radps!r}")
    if not (math.isfinite(mass_kg) and mass_kg > 0.0):
        raise ValueError(f"mass: must be positive, got {mass_kg!r}")
    kd = 2.0 * mass_kg * omega_radps
    return PDGains(Kp_Npm=mass_kg * omega_radps**2, Kdx_Nspm=kd, Kdy_Nspm=kd)


@dataclass(frozen=True)
class StepGains:
    """Feedback gains ``(h1, h2)`` of the foot-placement law (eq 19-20).

    Attributes:
        h1: Gain on the end-of-step leg inclination error (dimensionless, rad/rad).
        h2: Gain on the end-of-step inclination-rate error, in seconds (rad per rad/s).
    """

    h1: float
    h2: float


def step_gains_from_poles(lambda1: float, lambda2: float, b_radps: float, T_s: float) -> StepGains:
    """Gains that give the closed-loop step map the poles ``lambda1, lambda2`` (eq 20).

    The step map (eq 18) has ``A = [[ch, sh/b], [b sh, ch]]`` and input column
    ``B = (ch, b sh)`` with ``ch, sh = cosh, sinh(b T)``; ``A - B h`` has
    determinant ``1 - h1`` and trace ``ch (2 - h1) - b sh h2`` (CONVENTIONS.md),
    which fixes ``h1 = 1 - lambda1 lambda2`` and
    ``h2 = ((1 + lambda1 lambda2) ch - lambda1 - lambda2) / (b sh)``.
    Complex-conjugate poles are given by their real values here; pass real poles.
    """
    if not (b_radps > 0.0 and T_s > 0.0):
        raise ValueError(f"b and T must be positive, got b={b_radps!r} rad/s, T={T_s!r} s")
    ch = math.cosh(b_radps * T_s)
    sh = math.sinh(b_radps * T_s)
    prod = lambda1 * lambda2
    return StepGains(h1=1.0 - prod, h2=((1.0 + prod) * ch - lambda1 - lambda2) / (b_radps * sh))
