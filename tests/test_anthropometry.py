"""Anthropometry (Winter 2009, Table 4.1) -> Mono-Bi leg parameters, and the [patient] section."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afo_opt.anthropometry import (
    WINTER_FOOT_MASS_FRAC,
    WINTER_SHANK,
    WINTER_THIGH,
    leg_parameters_from_body,
    segments_from_body,
)
from afo_opt.model import LegModel
from afo_opt.params import ParameterError
from afo_opt.problem_file import ProblemFileError, parse_problem


def test_table_values_are_winters():
    # Winter (2009) Fig 4.1 / Table 4.1: leg 0.246 H, 0.0465 M, COM 0.433 proximal, k 0.302;
    # thigh 0.245 H, 0.100 M, 0.433, 0.323; foot 0.0145 M.
    assert (WINTER_SHANK.length_frac_of_height, WINTER_SHANK.mass_frac_of_body) == (0.246, 0.0465)
    assert (WINTER_SHANK.com_frac_from_proximal, WINTER_SHANK.gyration_frac_about_com) == (0.433, 0.302)
    assert (WINTER_THIGH.length_frac_of_height, WINTER_THIGH.mass_frac_of_body) == (0.245, 0.100)
    assert (WINTER_THIGH.com_frac_from_proximal, WINTER_THIGH.gyration_frac_about_com) == (0.433, 0.323)
    assert WINTER_FOOT_MASS_FRAC == 0.0145


def test_mapping_for_one_person_by_hand():
    p = leg_parameters_from_body(1.75, 70.0)
    l = 0.5 * (0.246 + 0.245) * 1.75
    assert p.l1_m == p.l2_m == pytest.approx(l, rel=1e-15)
    assert p.m1_kg == pytest.approx(0.0465 * 70.0)
    assert p.m2_kg == pytest.approx(7.0)
    assert p.m0_kg == pytest.approx(70.0 * (1 - 0.0465 - 0.1 - 0.0145))
    # Mass bookkeeping: the model plus the resting stance foot is the whole body.
    assert p.total_mass_kg + WINTER_FOOT_MASS_FRAC * 70.0 == pytest.approx(70.0, rel=1e-14)
    assert p.I1_kgm2 == pytest.approx(0.0465 * 70 * (0.302 * 0.246 * 1.75) ** 2)
    assert p.I2_kgm2 == pytest.approx(7.0 * (0.323 * 0.245 * 1.75) ** 2)
    assert p.com1_frac == pytest.approx(0.567) and p.com2_frac == pytest.approx(0.567)
    assert p.lm_ref_m == pytest.approx(0.975 * 2 * l)


def test_sixty_kg_person_is_close_to_table_one():
    # Table I's m0 = 50 kg corresponds to a ~60 kg person; its l = 0.4 m to H = 1.63 m.
    p = leg_parameters_from_body(0.4 / 0.2455, 60.0)
    assert p.m0_kg == pytest.approx(50.34)
    assert p.l_m == pytest.approx(0.4)
    assert p.lm_ref_m == pytest.approx(0.78)


@pytest.mark.parametrize("k,c", [(1.2, 1.0), (1.0, 1.5), (0.85, 0.7)])
def test_mass_matrix_scales_as_mass_times_length_squared(k, c):
    # Uniform geometric scaling by k and mass scaling by c: every term of M(q) is
    # a mass times a product of two lengths, so M(q; kH, cM) = c k^2 M(q; H, M),
    # and gravity torques scale as c k (mass times one length).
    base = LegModel.from_params(leg_parameters_from_body(1.7, 65.0))
    scaled = LegModel.from_params(leg_parameters_from_body(1.7 * k, 65.0 * c))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = np.array([rng.uniform(1.0, 2.2), rng.uniform(0.2, 1.5)])
        np.testing.assert_allclose(scaled.mass_matrix(q), c * k**2 * base.mass_matrix(q), rtol=1e-12)
        np.testing.assert_allclose(scaled.gravity_torques(q), c * k * base.gravity_torques(q), rtol=1e-12)


def test_segments_record_proximal_com():
    s = segments_from_body(1.8, 80.0)
    assert s.shank.com_from_proximal_m == pytest.approx(0.433 * 0.246 * 1.8)
    assert s.upper_body_mass_kg == pytest.approx(80.0 * 0.839)


@pytest.mark.parametrize(
    "h,m,frac,key",
    [(3.0, 70.0, 0.975, "height_m"), (1.7, 5.0, 0.975, "body_mass_kg"), (1.7, 70.0, 1.0, "lm_ref_frac"),
     (math.nan, 70.0, 0.975, "height_m")],
)  # fmt: skip
def test_unphysical_bodies_are_rejected(h, m, frac, key):
    with pytest.raises(ParameterError, match=f"^{key}: "):
        leg_parameters_from_body(h, m, frac)


def test_patient_section_fills_model():
    sc = parse_problem({"patient": {"height_m": 1.8, "body_mass_kg": 90.0}, "model": {"g_mps2": 9.81}})
    ref = leg_parameters_from_body(1.8, 90.0, g_mps2=9.81)
    assert sc.leg_params() == ref
    assert sc.model.to_params() == ref  # every consumer of [model] sees the person


def test_patient_section_errors():
    with pytest.raises(ProblemFileError, match=r"^f: model\.l1_m: set by the \[patient\] section"):
        parse_problem({"patient": {"height_m": 1.8, "body_mass_kg": 90.0}, "model": {"l1_m": 0.5}}, "f")
    with pytest.raises(ProblemFileError, match=r"^f: patient\.height_m: body height must lie in"):
        parse_problem({"patient": {"height_m": 0.2, "body_mass_kg": 90.0}}, "f")
    with pytest.raises(ProblemFileError, match=r"^f: patient\.body_mass_kg: Field required"):
        parse_problem({"patient": {"height_m": 1.8}}, "f")
    with pytest.raises(ProblemFileError, match=r"^f: patient\.weight_kg: unknown key"):
        parse_problem({"patient": {"height_m": 1.8, "body_mass_kg": 90.0, "weight_kg": 1}}, "f")
