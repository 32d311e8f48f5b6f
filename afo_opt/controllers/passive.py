"""Passive biarticular spring with the paper's variable velocity gain (eq 11, 13-15, errata E1, E2).

The biarticular torque is a spring, not a motor (eq 13-14)::

    tau12 = K_fix (theta12_0 - theta12)

and only the monoarticular ankle actuator ``tau1`` is commanded, by eq (11)
with a variable ``Kd`` chosen so that the PD law's own ``tau12`` (eq 12)
*would* equal the spring's torque: solving (12) = (13) for ``Kd`` (E2, written
here in the forward-``y_l`` sign of E1)::

    Kd = (K_fix (theta12_0 - theta12) + Kp l s (lm_ref - lm)) / den
    den = -l c v_ly_ref - l^2 (cos(theta2) dtheta1 + dtheta12)
        = l s v_lx - l c (v_ly_ref - v_ly)
    tau1 = Kp l s (lm_ref - lm) + Kd (-l s v_lx - l c (v_ly_ref - v_ly))

With this ``Kd`` the pair ``(tau1, tau12)`` is exactly the PD force of eq 9-10
with ``Kdx = Kdy = Kd`` mapped by ``J_leg^T``.

Guard (E2: ``den`` vanishes exactly when the velocity is tracked, i.e. in
normal operation). The rule, applied every tick:

1. If ``|den| < den_min_m2ps`` the raw gain is meaningless: keep what the
   previous tick did (its ``Kd``, or its fallback), counted in ``guard_holds``.
2. If the raw gain lies in ``[Kd_min, Kd_max]`` use it (the paper's law).
   ``Kd_min = 0`` by default because a negative velocity gain is the spring
   pushing the speed away from its reference, which no PD gain can express;
   ``Kd_max`` defaults to four times the pole-assignment gain ``2 M omega``.
3. Otherwise (counted in ``guard_out_of_bounds``) the spring's torque is
   inconsistent with any admissible velocity gain, and the one actuator left
   serves the leg length: ``guard="radial"`` (default) sets
   ``tau1 = tau12_spring + 2 l s (Kp (lm_ref - lm) - Kd_nom v_lx)``, i.e. the
   radial force of eq 9 with the nominal gains; ``guard="clamp"`` instead clamps
   ``Kd`` into the bounds and keeps eq 11. Clamping leaves the spring's
   unbalanced ``tau12 / (2 l s)`` in the radial force, which straightens the
   knee of the paper leg within 0.2 s (``lm_ref = 0.78`` is 2 cm short of a
   straight leg), so it is not the default.

The first tick of a stance starts from the pole-assignment gain. The guard
never produces a non-finite torque. ``info`` reports the raw and applied
``Kd`` (NaN on radial fallback ticks) and which rule acted (``guard`` = 0 none,
1 hold, 2 out of bounds).

Default spring equilibrium ``theta12_0 = 1.7 rad`` (not in the paper): it is
the least-squares equilibrium of the torque the fully actuated PD's
``tau12`` asks for over the paper stance from ``(1.8, 0.4)`` after its start
transient (``theta12 + tau12 / K_fix`` averages 1.70 rad with
``K_fix = 550``), so the spring supplies on average what the biarticular motor
would. The result depends strongly on it (docs/simulation.md has a table):
with the leg length held, the spring and gravity make the hip a linear
oscillator about ``phi_eq ~ 1.71 - theta12_0`` (rad from the vertical), so
above about 1.745 rad the hip never vaults over the ankle (``max_duration``)
and below it the hip goes the faster the smaller ``theta12_0`` (mean ``v_ly``
1.34 m/s at 1.70, 1.10 m/s at 1.74).
"""

from __future__ import annotations

import math

import numpy as np

from ..gains import PDGains, pd_gains_from_pole
from ..model import LegModel
from .base import Command, Reference

__all__ = ["PassiveSpringController", "variable_kd", "DEFAULT_THETA12_0_RAD", "DEFAULT_K_FIX_NMPRAD"]

DEFAULT_THETA12_0_RAD = 1.7
DEFAULT_K_FIX_NMPRAD = 550.0


def variable_kd(
    theta2_rad: float, dtheta1_radps: float, dtheta12_radps: float, theta12_rad: float, l_m: float, Kp_Npm: float,
    lm_ref_m: float, v_ly_ref_mps: float, K_fix_Nmprad: float, theta12_0_rad: float,
) -> tuple[float, float]:
    """Numerator and denominator of the variable gain (eq 15 corrected by E2, sign of E1).

    ``Kd = num / den`` makes eq (12) equal the spring torque of eq (13); ``den`` in m^2/s.
    """
    s = math.sin(0.5 * theta2_rad)
    c = math.cos(0.5 * theta2_rad)
    lm = 2.0 * l_m * c
    num = K_fix_Nmprad * (theta12_0_rad - theta12_rad) + Kp_Npm * l_m * s * (lm_ref_m - lm)
    den = -l_m * c * v_ly_ref_mps - l_m * l_m * (math.cos(theta2_rad) * dtheta1_radps + dtheta12_radps)
    return num, den


class PassiveSpringController:
    """Spring ``tau12`` plus ``tau1`` of eq (11) under the guarded variable gain of eq (15)/E2.

    Args:
        model: The leg.
        reference: The stance reference (leg length and ``v_ly``; ``v_lx_ref`` must be 0 as in the paper).
        K_fix_Nmprad: Spring stiffness (paper: 550 N m/rad).
        theta12_0_rad: Spring equilibrium thigh angle (default :data:`DEFAULT_THETA12_0_RAD`).
        omega_radps: Pole of eq 16 for ``Kp`` and the nominal ``Kd``.
        Kd_min_Nspm, Kd_max_Nspm: Guard bounds on the variable gain (defaults 0 and ``4 * 2 M omega``).
        den_min_m2ps: Below this ``|den|`` the last accepted gain is held (default ``1e-3 l^2`` per s).
    """

    #: The spring is not a motor: the simulator's torque limit applies to ``tau1`` only.
    #: tau12 is the spring: not a motor, never clipped, its work is free (afo_opt.metrics).
    actuation = "passive-spring"

    def __init__(
        self, model: LegModel, reference: Reference, K_fix_Nmprad: float = DEFAULT_K_FIX_NMPRAD,
        theta12_0_rad: float = DEFAULT_THETA12_0_RAD, omega_radps: float = 50.0, Kd_min_Nspm: float = 0.0,
        Kd_max_Nspm: float | None = None, den_min_m2ps: float | None = None, gains: PDGains | None = None,
        guard: str = "radial",
    ) -> None:
        if not (math.isfinite(K_fix_Nmprad) and K_fix_Nmprad >= 0.0):
            raise ValueError(f"K_fix_Nmprad: must be finite and >= 0, got {K_fix_Nmprad!r}")
        if not math.isfinite(theta12_0_rad):
            raise ValueError(f"theta12_0_rad: must be finite, got {theta12_0_rad!r}")
        self.name = "passive"
        self.l_m = model.params.l_m
        self.reference = reference
        self.gains = gains if gains is not None else pd_gains_from_pole(omega_radps, model.params.m0_kg)
        self.K_fix_Nmprad = float(K_fix_Nmprad)
        self.theta12_0_rad = float(theta12_0_rad)
        self.Kd_nominal_Nspm = self.gains.Kdy_Nspm
        self.Kd_min_Nspm = float(Kd_min_Nspm)
        self.Kd_max_Nspm = 4.0 * self.Kd_nominal_Nspm if Kd_max_Nspm is None else float(Kd_max_Nspm)
        if not self.Kd_min_Nspm <= self.Kd_max_Nspm:
            raise ValueError(f"Kd bounds: need Kd_min <= Kd_max, got [{self.Kd_min_Nspm!r}, {self.Kd_max_Nspm!r}]")
        self.den_min_m2ps = 1e-3 * self.l_m**2 if den_min_m2ps is None else float(den_min_m2ps)
        if guard not in ("radial", "clamp"):
            raise ValueError(f"guard: must be 'radial' or 'clamp', got {guard!r}")
        self.guard = guard
        self._Kd = self.Kd_nominal_Nspm
        self._last_radial = False
        self._ticks = 0
        self._holds = 0
        self._clamps = 0

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Start the stance from the pole-assignment gain (counters keep running)."""
        self._Kd = self.Kd_nominal_Nspm
        self._last_radial = False

    def spring_torque_Nm(self, theta12_rad: float) -> float:
        """``tau12 = K_fix (theta12_0 - theta12)`` (eq 13-14), N m."""
        return self.K_fix_Nmprad * (self.theta12_0_rad - theta12_rad)

    def passive_torque_Nm(self, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        """The spring's share ``(0, tau12)`` of the command; the simulator applies it continuously."""
        return 0.0, self.spring_torque_Nm(float(q[0] + q[1]))

    def command(self, t_s: float, q: np.ndarray, v: np.ndarray) -> Command:
        ref = self.reference.sample(t_s)
        l = self.l_m
        th2 = float(q[1])
        th12 = float(q[0] + q[1])
        d1 = float(v[0])
        d12 = float(v[0] + v[1])
        s, c = math.sin(0.5 * th2), math.cos(0.5 * th2)
        lm = 2.0 * l * c
        v_lx = l * s * (d1 - d12)
        v_ly = -l * c * (d1 + d12)
        num, den = variable_kd(th2, d1, d12, th12, l, self.gains.Kp_Npm, ref.lm_m, ref.v_ly_mps,
                               self.K_fix_Nmprad, self.theta12_0_rad)  # fmt: skip
        guard = 0.0
        kd_raw = num / den if den != 0.0 else math.inf
        radial = False
        if abs(den) < self.den_min_m2ps or not math.isfinite(kd_raw):
            guard = 1.0
            self._holds += 1
            radial = self._last_radial
        elif self.Kd_min_Nspm <= kd_raw <= self.Kd_max_Nspm:
            self._Kd = kd_raw
        else:
            guard = 2.0
            self._clamps += 1
            if self.guard == "clamp":
                self._Kd = min(max(kd_raw, self.Kd_min_Nspm), self.Kd_max_Nspm)
            else:
                radial = True
        self._last_radial = radial
        kd = self._Kd
        if radial:
            # Leg-length priority: tau1 makes f_lx the PD radial force of eq 9 (nominal Kd) given the spring.
            tau1 = self.spring_torque_Nm(th12) + 2.0 * l * s * (
                self.gains.Kp_Npm * (ref.lm_m - lm) + self.Kd_nominal_Nspm * (ref.v_lx_mps - v_lx)
            )
            kd = math.nan
        else:
            tau1 = self.gains.Kp_Npm * l * s * (ref.lm_m - lm) + kd * (-l * s * v_lx - l * c * (ref.v_ly_mps - v_ly))
        tau12 = self.spring_torque_Nm(th12)
        self._ticks += 1
        return Command(
            tau1, tau12,
            info={"Kd_Nspm": kd, "Kd_raw_Nspm": kd_raw if math.isfinite(kd_raw) else math.nan, "Kd_den_m2ps": den,
                  "guard": guard},
        )  # fmt: skip

    def stats(self) -> dict[str, float]:
        return {"controller_ticks": self._ticks, "guard_holds": self._holds, "guard_out_of_bounds": self._clamps,
                "guard_activations": self._holds + self._clamps}  # fmt: skip
