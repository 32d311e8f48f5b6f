"""Problem files (TOML) -> validated :class:`Scenario`.

A problem file describes one scenario, and optionally a ``[sweep]`` of
parameters to vary (see :mod:`afo_opt.batch`). Every section is optional and
defaults to the paper's values; unknown keys are errors, so a typo never
silently falls back to a default. Keys carry their unit as a suffix.

Errors are :class:`ProblemFileError` with a one-line message
``"<file>: <key>: <reason>"``.

Sections (all keys optional)::

    job = "simulate"            # simulate | plan | compare (what `afo-opt batch` runs)
    name = "paper"

    [model]                     # afo_opt.params.LegParameters fields
    m0_kg = 50.0                # ... l1_m, l2_m, I1_kgm2, I2_kgm2, com1_frac, g_mps2, lm_ref_m

    [start]                     # initial stance state; default: the paper's posture at rest
    theta1_rad = 1.8
    theta2_rad = 0.4
    dtheta1_radps = 0.0
    dtheta12_radps = 0.0        # absolute thigh rate

    [stance]
    speed_mps = 1.0             # forward tangential speed reference v_ly_ref
    omega_radps = 50.0          # PD pole (eq 16)
    control_rate_Hz = 1000.0
    torque_limit_Nm = 300.0     # optional, per actuator
    max_duration_s = 3.0

    [controller]
    kind = "pd"                 # pd | passive | cartesian | qp | qp-passive
    K_fix_Nmprad = 550.0        # passive spring (eq 13-14)
    theta12_0_rad = 1.7         # spring equilibrium (not in the paper)

    [qp]                        # qp / qp-passive controllers (docs/qp.md)
    w_lx_s4pm2 = 1.0            # weights of the leg-acceleration errors
    w_ly_s4pm2 = 1.0
    torque_reg = 1e-8           # |tau|^2 weight
    mu = 1.0                    # friction cone (inf: none); unilateral = true
    reference_mode = "leg-accel"  # leg-accel | paper-force
    solver = "osqp"             # osqp (in place) | daqp | proxqp | quadprog | clarabel

    [walk]
    steps = 1
    step_poles = [0.0, 0.0]     # step-to-step closed-loop poles (eq 20)
    upper_body_com_m = 0.0      # l of b^2 = g/(r+l)

    [patient]                   # optional: [model] from body size (Winter's table)
    height_m = 1.70             # see afo_opt.anthropometry; excludes [model] masses,
    body_mass_kg = 65.0         # lengths, inertias, COMs and lm_ref_m
    lm_ref_frac = 0.975         # lm_ref = lm_ref_frac * 2 l

    [sweep]                     # what `afo-opt batch` varies (docs/batch.md)
    mode = "product"            # product | zip
    "stance.speed_mps" = { start = 0.6, stop = 1.6, step = 0.1 }
    "controller.K_fix_Nmprad" = [300.0, 550.0, 800.0]
"""

from __future__ import annotations

import math
from dataclasses import fields
import re
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, field_validator, model_validator

from .params import LegParameters, ParameterError

__all__ = [
    "ProblemFileError",
    "ModelSection",
    "StartSection",
    "StanceSection",
    "ControllerSection",
    "WalkSection",
    "PlanSection",
    "QPSection",
    "PatientSection",
    "SweepSection",
    "Scenario",
    "load_problem",
    "read_toml",
    "parse_problem",
    "format_validation_error",
]


class ProblemFileError(ValueError):
    """A problem file that cannot be used; the message is one line naming file, key and reason."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)

    @model_validator(mode="after")
    def _no_nan(self) -> "_Section":
        # NaN is never a value (a NaN threshold would silently never fire); infinity is
        # allowed where a key documents it as "no bound".
        for name in type(self).model_fields:
            value = getattr(self, name)
            values = value if isinstance(value, (tuple, list)) else (value,)
            if any(isinstance(v, float) and math.isnan(v) for v in values):
                raise ValueError(f"{name}: must be a number, got nan")
        return self


class _ModelSectionBase(_Section):
    @model_validator(mode="after")
    def _physical(self) -> "_ModelSectionBase":
        try:
            self.to_params()
        except ParameterError as exc:
            raise ValueError(str(exc)) from None
        return self

    def to_params(self) -> LegParameters:
        return LegParameters(**self.model_dump())


# The keys and defaults are LegParameters' own (Table I), so the two can never drift apart.
ModelSection = create_model(
    "ModelSection",
    __base__=_ModelSectionBase,
    __doc__="The leg's physical parameters (Table I defaults); see :class:`LegParameters`.",
    **{f.name: (float, f.default) for f in fields(LegParameters)},
)


class StartSection(_Section):
    """Initial stance state: the paper's posture ``(1.8, 0.4)`` at rest by default."""

    theta1_rad: float = 1.8
    theta2_rad: float = 0.4
    dtheta1_radps: float = 0.0
    dtheta12_radps: float = 0.0

    @field_validator("theta2_rad")
    @classmethod
    def _knee(cls, v: float) -> float:
        if not 0.0 < v < math.pi:
            raise ValueError(f"knee angle must lie in (0, pi) rad (knee forward, not straight), got {v!r}")
        return v


class StanceSection(_Section):
    """Stance reference and control loop."""

    speed_mps: float = 1.0
    omega_radps: float = Field(50.0, gt=0.0)
    control_rate_Hz: float = Field(1000.0, gt=0.0, le=1e6)
    torque_limit_Nm: float | None = Field(None, gt=0.0)
    max_duration_s: float = Field(3.0, gt=0.0)
    # Simulator (afo_opt.simulate): RK4 steps per control period, kick-out leg angle
    # (None = pi - alpha0, the mirror of touch-down), failure floor and collapse length.
    # RK4 steps per control period; default: steps of at most 1 ms (afo_opt.simulate.MAX_STEP_S).
    substeps: int | None = Field(None, ge=1, le=1000)
    kick_out_alpha_rad: float | None = None
    floor_m: float = 0.0
    min_leg_length_m: float | None = Field(None, gt=0.0)

    @field_validator(
        "omega_radps", "control_rate_Hz", "torque_limit_Nm", "max_duration_s", "kick_out_alpha_rad", "floor_m",
        "min_leg_length_m",
    )
    @classmethod
    def _finite(cls, v: float | None) -> float | None:
        if v is not None and not math.isfinite(v):
            raise ValueError(f"must be finite (leave the key out for the default), got {v!r}")
        return v

    @field_validator("speed_mps")
    @classmethod
    def _speed(cls, v: float) -> float:
        if not (math.isfinite(v) and 0.0 < v <= 5.0):
            raise ValueError(f"walking speed must lie in (0, 5] m/s, got {v!r}")
        return v


ControllerKind = Literal["pd", "passive", "cartesian", "qp", "qp-passive"]


class ControllerSection(_Section):
    """Which stance controller, and its spring (passive variants)."""

    kind: ControllerKind = "pd"
    K_fix_Nmprad: float = Field(550.0, ge=0.0)
    # Default from afo_opt.controllers.passive.DEFAULT_THETA12_0_RAD (why 1.7: see there).
    theta12_0_rad: float = 1.7
    # Passive guard of the variable gain (eq 15/E2): bounds on Kd (None = 4 x 2 M omega) and rule.
    passive_Kd_min_Nspm: float = 0.0
    passive_Kd_max_Nspm: float | None = Field(None, gt=0.0)
    passive_guard: Literal["radial", "clamp"] = "radial"
    # Cartesian PD: world-frame velocity reference, horizontal (conventional) or tangential.
    cartesian_velocity_reference: Literal["horizontal", "tangential"] = "horizontal"

    @field_validator("K_fix_Nmprad", "theta12_0_rad", "passive_Kd_min_Nspm", "passive_Kd_max_Nspm")
    @classmethod
    def _finite(cls, v: float | None) -> float | None:
        if v is not None and not math.isfinite(v):
            raise ValueError(f"must be finite, got {v!r}")
        return v


class WalkSection(_Section):
    """Multi-step walking (Section V)."""

    steps: int = Field(1, ge=1, le=1000)
    step_poles: tuple[float, float] = (0.0, 0.0)
    upper_body_com_m: float = Field(0.0, ge=0.0)
    # Foot placement (eq 19/E5): fixed point of the stance law ("stance": dphi* = v_ref / lm_ref)
    # or of the free pendulum ("pendulum", eq 18); nominal inter-leg angle phi_r (None = from the start posture).
    fixed_point: Literal["stance", "pendulum"] = "stance"
    step_angle_rad: float | None = Field(None, gt=0.0, lt=2.0)
    # Instead of eq 19: place every new foot so that the new leg's inclination phi1 is this (rad,
    # negative = hip behind the foot), e.g. a plan's touch-down. None = the step-to-step law.
    touchdown_phi1_rad: float | None = Field(None, gt=-1.5, lt=0.0)

    @field_validator("step_poles")
    @classmethod
    def _poles(cls, v: tuple[float, float]) -> tuple[float, float]:
        if any(not (-1.0 < p < 1.0) for p in v):
            raise ValueError(f"step-to-step poles must lie inside the unit circle (-1, 1), got {list(v)}")
        return v


class PatientSection(_Section):
    """A person's height and mass; replaces the [model] section's masses, lengths and
    inertias by Winter's anthropometric table (see :mod:`afo_opt.anthropometry`)."""

    height_m: float
    body_mass_kg: float
    lm_ref_frac: float = 0.975

    @model_validator(mode="after")
    def _physical(self) -> "PatientSection":
        try:
            self.to_params()
        except ParameterError as exc:
            raise ValueError(str(exc)) from None
        return self

    def to_params(self, g_mps2: float = 9.8) -> LegParameters:
        from .anthropometry import leg_parameters_from_body

        return leg_parameters_from_body(self.height_m, self.body_mass_kg, self.lm_ref_frac, g_mps2)


#: [model] keys that a [patient] section sets (all but gravity).
PATIENT_MODEL_KEYS = ("m0_kg", "m1_kg", "m2_kg", "l1_m", "l2_m", "I1_kgm2", "I2_kgm2", "com1_frac", "com2_frac", "lm_ref_m")


def _sweep_range_values(key: str, spec: dict[str, Any]) -> tuple[float, ...]:
    """Values of ``{start, stop, step}`` (stop included within 1e-9 step) or ``{start, stop, num}``."""
    unknown = set(spec) - {"start", "stop", "step", "num"}
    if unknown:
        raise ValueError(f"{key}.{sorted(unknown)[0]}: unknown key (a range has start, stop and step or num)")
    for k in ("start", "stop"):
        if k not in spec:
            raise ValueError(f"{key}.{k}: missing (a range has start, stop and step or num)")
    if ("step" in spec) == ("num" in spec):
        raise ValueError(f"{key}: a range needs exactly one of step or num")
    for k, v in spec.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{key}.{k}: must be a finite number, got {v!r}")
    start, stop = float(spec["start"]), float(spec["stop"])
    if stop < start:
        raise ValueError(f"{key}.stop: must be >= start ({start!r}), got {stop!r}")
    if "step" in spec:
        step = float(spec["step"])
        if step <= 0.0:
            raise ValueError(f"{key}.step: must be > 0, got {step!r}")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
    else:
        n = spec["num"]
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"{key}.num: must be an integer >= 1, got {n!r}")
        step = (stop - start) / (n - 1) if n > 1 else 0.0
    if n > 100_000:
        raise ValueError(f"{key}: range has {n} values (limit 100000)")
    # 12 significant digits hide the binary noise of start + i*step (0.6 + 6*0.1).
    return tuple(float(f"{start + i * step:.12g}") for i in range(n))


class SweepSection(_Section):
    """Parameters to vary: ``"section.key" = [values]`` or ``{start, stop, step|num}``.

    ``mode = "product"`` (default) runs the cartesian product, ``"zip"`` pairs the
    i-th values (equal lengths). Ranges are expanded here; values are checked
    against their section when the cases are built (:mod:`afo_opt.batch.sweep`).
    """

    mode: Literal["product", "zip"] = "product"
    parameters: dict[str, tuple[Any, ...]]

    @model_validator(mode="before")
    @classmethod
    def _normalise(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        flat: dict[str, Any] = {}

        def walk(prefix: str, d: dict[str, Any]) -> None:
            for k, v in d.items():
                name = f"{prefix}.{k}" if prefix else k
                if isinstance(v, dict) and not ({"start", "stop", "step", "num"} & set(v)):
                    walk(name, v)  # unquoted dotted keys: stance.speed_mps = [...]
                else:
                    flat[name] = v

        walk("", {k: v for k, v in data.items() if k != "mode"})
        if not flat:
            raise ValueError("empty sweep: give at least one parameter to vary, e.g. \"stance.speed_mps\" = [0.8, 1.0]")
        params: dict[str, tuple[Any, ...]] = {}
        for key, spec in flat.items():
            section, _, field = key.partition(".")
            target = _SWEEPABLE.get(section)
            if target is None or not field or "." in field:
                raise ValueError(f"{key}: unknown sweep parameter (use section.key, sections: {', '.join(_SWEEPABLE)})")
            if field not in target.model_fields:
                raise ValueError(f"{key}: unknown key of [{section}]")
            if isinstance(spec, dict):
                values = _sweep_range_values(key, spec)
            elif isinstance(spec, list):
                if not spec:
                    raise ValueError(f"{key}: empty list of values")
                values = tuple(spec)
            else:
                raise ValueError(f"{key}: must be a list of values or a {{start, stop, step|num}} range, got {spec!r}")
            params[key] = values
        mode = data.get("mode", "product")
        if mode == "zip" and len({len(v) for v in params.values()}) > 1:
            lengths = ", ".join(f"{k}: {len(v)}" for k, v in params.items())
            raise ValueError(f"mode: zip needs lists of equal length, got {lengths}")
        return {"mode": mode, "parameters": params}

    @property
    def n_cases(self) -> int:
        lengths = [len(v) for v in self.parameters.values()]
        return lengths[0] if self.mode == "zip" else math.prod(lengths)


class PlanSection(_Section):
    """Trajectory design (``afo-opt plan``; see docs/planning.md and afo_opt.planning)."""

    kind: Literal["periodic-step", "stance"] = "periodic-step"
    intervals: int = Field(50, ge=2, le=2000)
    transcription: Literal["hermite-simpson", "trapezoidal"] = "hermite-simpson"
    solver: Literal["ipopt", "fatrop"] = "ipopt"
    speed_mps: float | None = Field(None, gt=0.0, le=5.0)  # periodic step; None = [stance] speed_mps
    step_time_s: float | None = Field(None, gt=0.0)  # periodic step: fixed cadence; None = free in bounds
    step_time_bounds_s: tuple[float, float] = (0.5, 1.0)
    duration_s: float | None = Field(None, gt=0.0)  # stance: fixed duration
    duration_bounds_s: tuple[float, float] | None = None  # stance: free duration in bounds
    end_theta1_rad: float | None = None  # stance end state (all four, or none: kick-out / free end)
    end_theta2_rad: float | None = None
    end_dtheta1_radps: float | None = None
    end_dtheta12_radps: float | None = None
    end_leg_angle_rad: float | None = None  # stance kick-out leg angle; None = pi - alpha_start
    torque_limit_Nm: float = Field(300.0, gt=0.0)
    w1: float = Field(1.0, ge=0.0)
    w12: float = Field(1.0, ge=0.0)
    w_work: float = Field(0.0, ge=0.0)
    w_rate: float = Field(0.0, ge=0.0)
    knee_min_rad: float = 0.1
    knee_max_rad: float = 2.8
    leg_length_constraint: bool = True
    # Leg length |hip| as fractions of the reach l1 + l2 (scales with [patient]): 0.60-0.78 m for the
    # paper's leg. The upper bound keeps the knee bent, as the paper's lm_ref = 0.78 m does: a straight
    # knee is singular in the leg coordinates, and a walk's leg change needs reach to spare.
    lm_min_frac: float = Field(0.75, gt=0.0)
    lm_max_frac: float = Field(0.985, gt=0.0, le=1.0)
    unilateral: bool = True
    friction_cone: bool = True
    friction_mu: float = Field(1.0, gt=0.0)
    hip_floor_constraint: bool = True
    hip_min_y_m: float = 0.2
    passive: bool = False  # tau12 = K_fix (theta12_0 - theta12), values from [controller]
    optimize_spring: bool = False  # co-design K_fix and theta12_0 within the bounds below
    K_min_Nmprad: float = Field(0.0, ge=0.0)
    K_max_Nmprad: float = Field(3000.0, gt=0.0)
    theta12_0_min_rad: float = 0.0
    theta12_0_max_rad: float = 4.0
    tol: float = Field(1e-8, gt=0.0)
    max_iter: int = Field(500, ge=1)
    codegen: bool = False  # compile the solver to C once (gcc, 1-2 minutes) and cache it on disk

    @field_validator(
        "speed_mps", "step_time_s", "duration_s", "end_theta1_rad", "end_theta2_rad", "end_dtheta1_radps",
        "end_dtheta12_radps", "end_leg_angle_rad", "torque_limit_Nm", "w1", "w12", "w_work", "w_rate",
        "friction_mu", "hip_min_y_m", "tol", "step_time_bounds_s", "duration_bounds_s",
    )
    @classmethod
    def _finite(cls, v: Any) -> Any:
        # Infinity means "no bound" only for the knee range and the spring's bounds.
        values = v if isinstance(v, (tuple, list)) else (v,)
        if any(x is not None and not math.isfinite(x) for x in values):
            raise ValueError(f"must be finite, got {v!r}")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> "PlanSection":
        for lo, hi in (("knee_min_rad", "knee_max_rad"), ("lm_min_frac", "lm_max_frac"), ("K_min_Nmprad", "K_max_Nmprad"),
                       ("theta12_0_min_rad", "theta12_0_max_rad")):  # fmt: skip
            if not getattr(self, lo) < getattr(self, hi):
                raise ValueError(f"{lo}: must be below {hi}, got {getattr(self, lo)!r} >= {getattr(self, hi)!r}")
        for name in ("step_time_bounds_s", "duration_bounds_s"):
            b = getattr(self, name)
            if b is not None and not 0.0 < b[0] <= b[1]:
                raise ValueError(f"{name}: must satisfy 0 < lower <= upper, got {list(b)}")
        ends = [self.end_theta1_rad, self.end_theta2_rad, self.end_dtheta1_radps, self.end_dtheta12_radps]
        if any(e is not None for e in ends) and any(e is None for e in ends):
            raise ValueError("end_theta1_rad: give all four end_* state keys or none")
        if self.duration_s is not None and self.duration_bounds_s is not None:
            raise ValueError("duration_s: give duration_s (fixed) or duration_bounds_s (free), not both")
        if self.end_leg_angle_rad is not None and self.end_theta1_rad is not None:
            raise ValueError("end_leg_angle_rad: give an end leg angle or a full end state (end_*), not both")
        return self


class QPSection(_Section):
    """The ``qp`` / ``qp-passive`` controllers (afo_opt.controllers.qp; docs/qp.md).

    Weights: ``w_lx_s4pm2``, ``w_ly_s4pm2`` on the squared radial and tangential
    leg-acceleration errors (s^4/m^2), ``torque_reg`` on ``|tau|^2`` (1/(N m)^2,
    tiny: it only breaks ties). ``mu`` is the foot's friction coefficient
    (``inf`` = no friction cone), ``unilateral`` keeps the ankle's normal
    force >= 0. The torque limit is ``[stance] torque_limit_Nm``.
    """

    w_lx_s4pm2: float = Field(1.0, gt=0.0)
    w_ly_s4pm2: float = Field(1.0, gt=0.0)
    torque_reg: float = Field(1e-8, ge=0.0)
    mu: float = Field(1.0, ge=0.0)
    unilateral: bool = True
    torque_rate_limit_Nmps: float | None = Field(None, gt=0.0)
    reference_mode: Literal["leg-accel", "paper-force"] = "leg-accel"
    solver: str = "osqp"
    fallback: Literal["pd", "hold"] = "pd"
    retry_solver: str | None = None  # e.g. "daqp": re-solve a tick OSQP did not solve, before the fallback

    @field_validator("w_lx_s4pm2", "w_ly_s4pm2", "torque_reg")
    @classmethod
    def _finite_weight(cls, v: float) -> float:
        if not math.isfinite(v):
            raise ValueError(f"must be finite, got {v!r}")
        return v


class Scenario(_Section):
    """One validated scenario; the library objects come from its ``to_*`` helpers."""

    job: Literal["simulate", "plan", "compare"] = "simulate"
    name: str = "paper"
    model: ModelSection = ModelSection()
    start: StartSection = StartSection()
    stance: StanceSection = StanceSection()
    controller: ControllerSection = ControllerSection()
    walk: WalkSection = WalkSection()
    plan: PlanSection = PlanSection()
    qp: QPSection = QPSection()
    patient: PatientSection | None = None
    sweep: SweepSection | None = None

    @model_validator(mode="before")
    @classmethod
    def _patient_sets_model(cls, data: Any) -> Any:
        # A valid [patient] fills [model] from anthropometry, so every consumer of
        # scenario.model sees the person; an invalid one is reported by field validation.
        if not isinstance(data, dict) or not isinstance(data.get("patient"), dict):
            return data
        model = data.get("model", {})
        if not isinstance(model, dict):
            return data
        try:
            patient = PatientSection.model_validate(data["patient"])
        except ValidationError:
            return data
        clash = [k for k in PATIENT_MODEL_KEYS if k in model]
        if clash:
            raise ValueError(f"model.{clash[0]}: set by the [patient] section (anthropometry); remove one of them")
        derived = patient.to_params(float(model.get("g_mps2", 9.8)))
        return {**data, "model": {**model, **{k: getattr(derived, k) for k in PATIENT_MODEL_KEYS}}}

    def leg_params(self) -> LegParameters:
        return self.model.to_params()


#: Sections whose keys a [sweep] may vary.
def _scenario_sections() -> dict[str, type[BaseModel]]:
    # Derived from Scenario, so a section added there is sweepable without another edit here.
    import typing

    out: dict[str, type[BaseModel]] = {}
    for name, f in Scenario.model_fields.items():
        for t in (f.annotation, *typing.get_args(f.annotation)):
            if isinstance(t, type) and issubclass(t, _Section) and t is not SweepSection:
                out[name] = t
                break
    return out


_SWEEPABLE: dict[str, type[BaseModel]] = _scenario_sections()


def format_validation_error(exc: ValidationError) -> str:
    """The first error of a pydantic validation as ``key: reason``."""
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    # Cross-field checks (e.g. LegParameters) name their own key: "key: reason".
    named = re.match(r"^([A-Za-z_][A-Za-z0-9_.]*): (.*)$", msg)
    if named and err["type"] == "value_error":
        loc = f"{loc}.{named.group(1)}" if loc else named.group(1)
        msg = named.group(2)
    if "input" in err and err["type"] not in ("value_error", "extra_forbidden", "missing"):
        msg = f"{msg} (got {err['input']!r})"
    return f"{loc}: {msg}" if loc else msg


def parse_problem(data: dict[str, Any], source: str = "<problem>") -> Scenario:
    """Validate a problem already parsed from TOML (a dict) into a :class:`Scenario`."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ProblemFileError(f"{source}: {format_validation_error(exc)}") from None


def read_toml(path: str | Path) -> dict[str, Any]:
    """The TOML document at ``path`` as a dict.

    Raises:
        ProblemFileError: missing or unreadable file, or a TOML syntax error (one line naming the file).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProblemFileError(f"{path}: no such problem file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ProblemFileError(f"{path}: cannot read: {exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemFileError(f"{path}: not valid TOML: {exc}") from None


def load_problem(path: str | Path) -> Scenario:
    """Read and validate a TOML problem file.

    Raises:
        ProblemFileError: missing or unreadable file, TOML syntax error, unknown
            key, wrong type or unphysical value (one line: file, key, reason).
    """
    path = Path(path)
    return parse_problem(read_toml(path), str(path))
