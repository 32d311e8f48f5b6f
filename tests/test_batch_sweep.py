"""Sweep expansion: ranges, product and zip order, case keys, and up-front validation of every case."""

from __future__ import annotations

import pytest

from afo_opt.batch.sweep import case_key, expand_cases, load_study
from afo_opt.problem_file import ProblemFileError, parse_problem


def speeds(spec):
    return parse_problem({"sweep": {"stance.speed_mps": spec}}).sweep.parameters["stance.speed_mps"]


def test_step_range_includes_stop_and_hides_binary_noise():
    v = speeds({"start": 0.6, "stop": 1.6, "step": 0.1})
    assert v == (0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6)
    assert 0.6 + 6 * 0.1 != 1.2 and v[6] == 1.2  # rounded to 12 significant digits
    assert speeds({"start": 0.5, "stop": 1.0, "step": 0.2}) == (0.5, 0.7, 0.9)  # stop not on the grid


def test_num_range_is_linspace():
    assert speeds({"start": 1.0, "stop": 2.0, "num": 5}) == (1.0, 1.25, 1.5, 1.75, 2.0)
    assert speeds({"start": 1.0, "stop": 2.0, "num": 1}) == (1.0,)


def test_product_order_first_key_slowest_and_zip_pairs():
    data = {"sweep": {"stance.speed_mps": [0.8, 1.0], "controller.K_fix_Nmprad": [100, 200, 300]}}
    st = expand_cases(data, "f", job="statics")
    assert [tuple(c.inputs.values()) for c in st.cases] == [
        (0.8, 100.0), (0.8, 200.0), (0.8, 300.0), (1.0, 100.0), (1.0, 200.0), (1.0, 300.0)
    ]  # fmt: skip
    assert [c.index for c in st.cases] == list(range(6))
    data = {"sweep": {"mode": "zip", "stance.speed_mps": [0.8, 1.0], "controller.K_fix_Nmprad": [100, 200]}}
    st = expand_cases(data, "f", job="statics")
    assert [tuple(c.inputs.values()) for c in st.cases] == [(0.8, 100.0), (1.0, 200.0)]


def test_unquoted_dotted_keys_equal_quoted():
    a = expand_cases({"sweep": {"stance": {"speed_mps": [0.8, 1.2]}}}, "f")
    b = expand_cases({"sweep": {"stance.speed_mps": [0.8, 1.2]}}, "f")
    assert [c.key for c in a.cases] == [c.key for c in b.cases]


def test_cases_are_validated_scenarios():
    st = expand_cases({"controller": {"kind": "passive"}, "sweep": {"controller.theta12_0_rad": [1.5, 1.9]}}, "f")
    sc = st.cases[1].scenario()
    assert sc.controller.theta12_0_rad == 1.9 and sc.controller.kind == "passive" and sc.sweep is None


def test_no_sweep_is_one_case():
    st = expand_cases({"stance": {"speed_mps": 1.2}}, "f")
    assert len(st.cases) == 1 and st.sweep_keys == () and st.cases[0].inputs == {}


def test_key_depends_on_physics_only():
    sc = parse_problem({"stance": {"speed_mps": 1.0}})
    same = parse_problem({"name": "other name", "stance": {"speed_mps": 1}, "model": {"m0_kg": 50}})
    assert case_key(sc, "simulate") == case_key(same, "simulate")  # name, int vs float, explicit default
    assert case_key(sc, "simulate") != case_key(sc, "plan")
    moved = parse_problem({"stance": {"speed_mps": 1.0 + 1e-15}})
    assert case_key(sc, "simulate") != case_key(moved, "simulate")
    # The same case at another position of another sweep has the same key.
    a = expand_cases({"sweep": {"stance.speed_mps": [0.8, 1.0]}}, "f")
    b = expand_cases({"sweep": {"stance.speed_mps": [1.0, 1.4, 0.8]}}, "f")
    assert a.cases[0].key == b.cases[2].key and a.cases[1].key == b.cases[0].key


def test_patient_sweep_rebuilds_the_model():
    st = expand_cases({"sweep": {"patient.height_m": [1.6, 1.8], "patient.body_mass_kg": [60.0]}}, "f")
    l = [c.scenario().leg_params().l_m for c in st.cases]
    assert l == pytest.approx([0.2455 * 1.6, 0.2455 * 1.8])


@pytest.mark.parametrize(
    "sweep,message",
    [
        ({"model.lm_ref_m": [0.7, 0.85]}, r"^f: sweep\.model\.lm_ref_m = 0\.85 \(case 1\): model\.lm_ref_m: must lie in \(0, 0\.8\)"),
        ({"stance.speed_mps": [1.0, 9.0]}, r"^f: sweep\.stance\.speed_mps = 9\.0 \(case 1\): stance\.speed_mps: walking speed"),
        ({"patient.height_m": [1.7]}, r"^f: sweep\.patient\.height_m = 1\.7 \(case 0\): patient\.body_mass_kg: Field required"),
        ({"start.theta2_rad": [0.4, 0.0]}, r"^f: sweep\.start\.theta2_rad = 0\.0 \(case 1\): start\.theta2_rad: knee angle"),
        ({"stance.speed_mps": [1.0, 1.0]}, r"^f: sweep: cases 0 and 1 are the same case"),
        ({"stance.speed_mps": []}, r"^f: sweep\.stance\.speed_mps: empty list of values$"),
        ({}, r"^f: sweep: empty sweep"),
        ({"stance.sped_mps": [1.0]}, r"^f: sweep\.stance\.sped_mps: unknown key of \[stance\]$"),
        ({"body.m0_kg": [1.0]}, r"^f: sweep\.body\.m0_kg: unknown sweep parameter"),
        ({"stance.speed_mps": 1.0}, r"^f: sweep\.stance\.speed_mps: must be a list of values or a"),
        ({"stance.speed_mps": {"start": 1, "stop": 2}}, r"^f: sweep\.stance\.speed_mps: a range needs exactly one of step or num"),
        ({"stance.speed_mps": {"start": 1, "stop": 2, "step": 0}}, r"^f: sweep\.stance\.speed_mps\.step: must be > 0"),
        ({"stance.speed_mps": {"start": 1, "stop": 2, "num": 0}}, r"^f: sweep\.stance\.speed_mps\.num: must be an integer >= 1"),
        ({"stance.speed_mps": {"start": 1, "stop": 2, "stp": 1}}, r"^f: sweep\.stance\.speed_mps\.stp: unknown key"),
        ({"mode": "zip", "stance.speed_mps": [1.0], "walk.steps": [1, 2]}, r"^f: sweep\.mode: zip needs lists of equal length"),
        ({"mode": "cross", "stance.speed_mps": [1.0]}, r"^f: sweep\.mode: Input should be 'product' or 'zip'"),
    ],
)  # fmt: skip
def test_bad_sweeps_name_key_and_reason(sweep, message):
    with pytest.raises(ProblemFileError, match=message):
        expand_cases({"sweep": sweep}, "f")


def test_unknown_job_override():
    with pytest.raises(ProblemFileError, match=r"^f: job: unknown job 'fly'"):
        expand_cases({}, "f", job="fly")


def test_load_study_missing_and_bad_toml(tmp_path):
    with pytest.raises(ProblemFileError, match="no such problem file"):
        load_study(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\n")
    with pytest.raises(ProblemFileError, match=r"bad\.toml: not valid TOML"):
        load_study(bad)


@pytest.mark.parametrize("name", ["paper-stance", "paper-walk", "speed-sweep", "spring-grid", "patient-study"])
def test_shipped_studies_load(name):
    from pathlib import Path

    st = load_study(Path(__file__).parent.parent / "problems" / f"{name}.toml")
    n = {"paper-stance": 2, "paper-walk": 2, "speed-sweep": 11, "spring-grid": 30, "patient-study": 20}[name]
    assert len(st.cases) == n and len({c.key for c in st.cases}) == n


def test_too_many_cases_is_a_bad_problem():
    big = {"sweep": {k: {"start": 0.1, "stop": 1.0, "num": 400} for k in ("stance.speed_mps", "walk.upper_body_com_m")}}
    with pytest.raises(ProblemFileError, match=r"^f: sweep: 160000 cases \(limit 100000\)"):
        expand_cases(big, "f")


def test_every_problem_file_in_the_repo_expands():
    from pathlib import Path

    for f in sorted((Path(__file__).parent.parent / "problems").glob("*.toml")):
        st = load_study(f)  # e.g. stance-1.0 has infinite knee bounds: keys must still hash
        assert len(st.cases) >= 1 and all(len(c.key) == 16 for c in st.cases), f
