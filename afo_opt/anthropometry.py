"""Leg parameters from body height and mass by a standard anthropometric table.

Source: D. A. Winter, *Biomechanics and Motor Control of Human Movement*,
4th ed., Wiley, 2009, chapter 4 "Anthropometry": Figure 4.1 (segment lengths
as fractions of body height ``H``, after Drillis and Contini 1966) and
Table 4.1 (segment mass / body mass, centre of mass / segment length from the
proximal end, radius of gyration about the centre of mass / segment length,
after Dempster 1955).

==========  ===============  =============  ==================  ===========
segment     length / H       mass / M       COM from proximal   k_COM / L
==========  ===============  =============  ==================  ===========
foot        0.039 (height)   0.0145         --                  --
shank (1)   0.246            0.0465         0.433 (from knee)   0.302
thigh (2)   0.245            0.100          0.433 (from hip)    0.323
==========  ===============  =============  ==================  ===========

Mapping onto the Mono-Bi leg (CONVENTIONS.md):

- The leg coordinates (eq 3-8) need ``l1 == l2``: both links get the **mean**
  of the shank and thigh lengths, ``l = (0.246 + 0.245) H / 2 = 0.2455 H``
  (the two differ by 0.4 %, so the leg's reach ``2 l`` is preserved exactly).
- ``m1`` = shank mass, ``m2`` = thigh mass.
- ``m0`` (the point mass at the hip) = everything that is not the stance leg:
  body mass minus the stance shank, thigh and foot,
  ``m0 = (1 - 0.0465 - 0.100 - 0.0145) M = 0.839 M``. The stance foot rests on
  the ground below the ankle pivot and does not move, so it belongs to
  neither link nor ``m0``; the swing leg is lumped into ``m0`` like the trunk.
  (For ``M = 60 kg`` this gives ``m0 = 50.3 kg``, close to Table I's 50 kg.)
- Centres of mass: ``com1_frac`` is measured from the ankle (the shank's
  distal end) and ``com2_frac`` from the knee (the thigh's distal end), so
  both are ``1 - 0.433 = 0.567``.
- Inertias about each link's own centre of mass: ``I = m (k L)^2`` with the
  segment's own length ``L`` (not the averaged ``l``).
- ``lm_ref = lm_ref_frac * 2 l``; the default ``0.975`` is Table I's ratio
  ``0.78 / 0.8``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import LegParameters, ParameterError

__all__ = [
    "WINTER_SHANK",
    "WINTER_THIGH",
    "WINTER_FOOT_MASS_FRAC",
    "SegmentTable",
    "Segment",
    "BodySegments",
    "segments_from_body",
    "leg_parameters_from_body",
]


@dataclass(frozen=True)
class SegmentTable:
    """One row of Winter's tables: fractions of body height/mass and of segment length."""

    length_frac_of_height: float
    mass_frac_of_body: float
    com_frac_from_proximal: float
    gyration_frac_about_com: float


#: Winter (2009) Fig 4.1 and Table 4.1, "leg" (knee to ankle).
WINTER_SHANK = SegmentTable(0.246, 0.0465, 0.433, 0.302)
#: Winter (2009) Fig 4.1 and Table 4.1, "thigh" (greater trochanter to knee).
WINTER_THIGH = SegmentTable(0.245, 0.100, 0.433, 0.323)
#: Winter (2009) Table 4.1, "foot".
WINTER_FOOT_MASS_FRAC = 0.0145

#: Default reference leg length as a fraction of the reach 2 l (Table I: 0.78 / 0.8).
DEFAULT_LM_REF_FRAC = 0.975


@dataclass(frozen=True)
class Segment:
    """A body segment scaled to one person (SI units)."""

    length_m: float
    mass_kg: float
    com_from_proximal_m: float
    I_com_kgm2: float


@dataclass(frozen=True)
class BodySegments:
    """The stance leg's segments of one person, and the rest of the body."""

    height_m: float
    body_mass_kg: float
    shank: Segment
    thigh: Segment
    foot_mass_kg: float

    @property
    def upper_body_mass_kg(self) -> float:
        """``m0``: body mass minus the stance shank, thigh and foot (see module doc)."""
        return self.body_mass_kg - self.shank.mass_kg - self.thigh.mass_kg - self.foot_mass_kg


def _segment(row: SegmentTable, height_m: float, body_mass_kg: float) -> Segment:
    length = row.length_frac_of_height * height_m
    mass = row.mass_frac_of_body * body_mass_kg
    return Segment(
        length_m=length,
        mass_kg=mass,
        com_from_proximal_m=row.com_frac_from_proximal * length,
        I_com_kgm2=mass * (row.gyration_frac_about_com * length) ** 2,
    )


def _check_body(height_m: float, body_mass_kg: float) -> None:
    if not (math.isfinite(height_m) and 0.5 <= height_m <= 2.5):
        raise ParameterError(f"height_m: body height must lie in [0.5, 2.5] m, got {height_m!r}")
    if not (math.isfinite(body_mass_kg) and 10.0 <= body_mass_kg <= 300.0):
        raise ParameterError(f"body_mass_kg: body mass must lie in [10, 300] kg, got {body_mass_kg!r}")


def segments_from_body(height_m: float, body_mass_kg: float) -> BodySegments:
    """Shank, thigh and foot of a person of the given height and mass (Winter 2009, Table 4.1)."""
    _check_body(height_m, body_mass_kg)
    return BodySegments(
        height_m=float(height_m),
        body_mass_kg=float(body_mass_kg),
        shank=_segment(WINTER_SHANK, height_m, body_mass_kg),
        thigh=_segment(WINTER_THIGH, height_m, body_mass_kg),
        foot_mass_kg=WINTER_FOOT_MASS_FRAC * body_mass_kg,
    )


def leg_parameters_from_body(
    height_m: float,
    body_mass_kg: float,
    lm_ref_frac: float = DEFAULT_LM_REF_FRAC,
    g_mps2: float = 9.8,
) -> LegParameters:
    """Mono-Bi :class:`LegParameters` for a person (mapping in the module docstring).

    Raises:
        ParameterError: height or mass outside a human range, or ``lm_ref_frac``
            outside ``(0, 1)``.
    """
    if not (math.isfinite(lm_ref_frac) and 0.0 < lm_ref_frac < 1.0):
        raise ParameterError(f"lm_ref_frac: must lie in (0, 1) (fraction of the reach 2 l), got {lm_ref_frac!r}")
    seg = segments_from_body(height_m, body_mass_kg)
    l_m = 0.5 * (seg.shank.length_m + seg.thigh.length_m)
    return LegParameters(
        m0_kg=seg.upper_body_mass_kg,
        m1_kg=seg.shank.mass_kg,
        m2_kg=seg.thigh.mass_kg,
        l1_m=l_m,
        l2_m=l_m,
        I1_kgm2=seg.shank.I_com_kgm2,
        I2_kgm2=seg.thigh.I_com_kgm2,
        # Winter measures COM from the proximal end; ours are from the distal end.
        com1_frac=1.0 - WINTER_SHANK.com_frac_from_proximal,
        com2_frac=1.0 - WINTER_THIGH.com_frac_from_proximal,
        g_mps2=g_mps2,
        lm_ref_m=lm_ref_frac * 2.0 * l_m,
    )
