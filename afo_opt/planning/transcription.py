"""Direct-collocation transcriptions: Hermite-Simpson (default) and trapezoidal.

Each transcription states, for one mesh interval of length ``h``, the defect
equations that tie the knot states ``x_k, x_{k+1}`` (and for Hermite-Simpson the
midpoint ``x_m``) to the dynamics ``f = dx/dt`` evaluated there, the quadrature
of a running cost, and the interpolant a tracker samples between knots. The
same formulas serve CasADi symbols (problem building) and numpy arrays
(:meth:`afo_opt.planning.plan.Plan.sample`, defects), so a plan is always read
back the way it was solved.

Hermite-Simpson (separated form, Betts 2010; Kelly 2017 eq 4.x):

- ``x_m = (x_k + x_{k+1}) / 2 + h / 8 (f_k - f_{k+1})``,
- ``x_{k+1} = x_k + h / 6 (f_k + 4 f_m + f_{k+1})``,
- Simpson quadrature; ``u`` quadratic through ``u_k, u_m, u_{k+1}``; ``x`` cubic
  with ``dx/dt`` quadratic through ``f_k, f_m, f_{k+1}``.

Trapezoidal: ``x_{k+1} = x_k + h / 2 (f_k + f_{k+1})``, trapezoid quadrature,
``u`` linear and ``x`` quadratic with ``dx/dt`` linear.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Transcription", "HERMITE_SIMPSON", "TRAPEZOIDAL", "TRANSCRIPTIONS", "get_transcription"]


@dataclass(frozen=True)
class Transcription:
    """One collocation scheme (see the module docstring for the formulas).

    Attributes:
        name: ``"hermite-simpson"`` or ``"trapezoidal"``.
        has_midpoints: Whether each interval carries a midpoint state and control.
        order: Local order of accuracy of the state (4 for HS, 2 for trapezoidal).
    """

    name: str
    has_midpoints: bool
    order: int

    def defects(self, h, xk, xk1, fk, fk1, xm=None, fm=None) -> list:
        """Defect vectors of one interval (zero at a solution): ``[d]`` or ``[d_mid, d]``."""
        if self.has_midpoints:
            d_mid = xm - 0.5 * (xk + xk1) - h / 8.0 * (fk - fk1)
            d = xk1 - xk - h / 6.0 * (fk + 4.0 * fm + fk1)
            return [d_mid, d]
        return [xk1 - xk - 0.5 * h * (fk + fk1)]

    def quadrature(self, h, Lk, Lk1, Lm=None):
        """Integral of a running cost over one interval."""
        if self.has_midpoints:
            return h / 6.0 * (Lk + 4.0 * Lm + Lk1)
        return 0.5 * h * (Lk + Lk1)

    def interpolate(
        self, s: float, h: float, xk: np.ndarray, fk: np.ndarray, fk1: np.ndarray, uk: np.ndarray, uk1: np.ndarray,
        fm: np.ndarray | None = None, um: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(x, dx/dt, u)`` at ``s`` seconds into an interval (``0 <= s <= h``), numpy."""
        r = s / h
        if self.has_midpoints:
            # dx/dt quadratic through (0, f_k), (h/2, f_m), (h, f_k1); x its integral from x_k.
            c1 = -3.0 * fk + 4.0 * fm - fk1
            c2 = 2.0 * fk - 4.0 * fm + 2.0 * fk1
            xdot = fk + c1 * r + c2 * r * r
            x = xk + h * (fk * r + c1 * r * r / 2.0 + c2 * r**3 / 3.0)
            u = uk * (1 - r) * (1 - 2 * r) + um * 4 * r * (1 - r) + uk1 * r * (2 * r - 1)
            return x, xdot, u
        xdot = fk + (fk1 - fk) * r
        x = xk + h * (fk * r + (fk1 - fk) * r * r / 2.0)
        return x, xdot, uk + (uk1 - uk) * r


HERMITE_SIMPSON = Transcription("hermite-simpson", True, 4)
TRAPEZOIDAL = Transcription("trapezoidal", False, 2)
TRANSCRIPTIONS = {t.name: t for t in (HERMITE_SIMPSON, TRAPEZOIDAL)}


def get_transcription(name: str) -> Transcription:
    """The transcription called ``name`` (``hermite-simpson`` / ``hs``, ``trapezoidal`` / ``trap``)."""
    alias = {"hs": "hermite-simpson", "trap": "trapezoidal"}
    key = alias.get(name, name)
    if key not in TRANSCRIPTIONS:
        raise ValueError(f"transcription: unknown {name!r}, expected one of {sorted(TRANSCRIPTIONS)}")
    return TRANSCRIPTIONS[key]
