"""``ladderjax explain``: why one run of a results table stopped, and which hardware change helps.

:func:`ladderjax.report.results_file.find_row` picks the (variant, ladder, seed) row of a results
table; :func:`load_case` loads its plan and chooses the configuration to differentiate at;
:func:`explain` computes the
blocking margin (or, for a plan with nothing blocked, the tightest margins) and its sensitivities
(:class:`~.evaluate.SensitivityEngine`); :func:`format_explanation` prints them.

Which configuration: a plan stores only planned configurations (and their stances), never the
rejected samples of the step that failed. So for a blocked run this is the LAST PLANNED
configuration, at its own stance: the one the blocked primitive starts from (its stance's
contacts are the ones the blocked step keeps, but the moving limb is still on its old hold).
The blocking constraint's element (a geom pair, a joint) is then evaluated there: its margin is
still >= 0 (the configuration is feasible), and its gradient says which hardware change opens
it further. A fully planned run explains its last configuration's tightest margins.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ladderjax.config.strict import from_mapping
from ladderjax.errors import ConfigError, field_error
from ladderjax.feasibility.holds import Stance
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.plan import Plan, stances_in
from ladderjax.planner.plan_file import load_plan
from ladderjax.sensitivity.evaluate import (
    MarginKind,
    MarginSensitivity,
    MarginSpec,
    SensitivityEngine,
)
from ladderjax.sensitivity.parameters import DEFAULT_PARAMETERS, PARAMETERS
from ladderjax.variants.hardware import HardwareVariant


def row_text(row: pd.Series) -> str:
    """A results row in one line: its key, primitives planned and plan file."""
    r = row.to_dict()
    return (
        f"row: variant {r['variant']}, incline {float(r['incline_deg']):g} deg, spacing "
        f"{float(r['rung_spacing_m']):g} m, seed {int(r['seed'])}: {int(r['n_planned'])} "
        f"primitives planned; plan {r['plan_path']}"
    )


@dataclass(frozen=True, eq=False)
class Case:
    """One configuration to explain.

    Attributes:
        ladder: The ladder; ``variant`` the hardware variant (from the plan).
        plan: The loaded plan (stances mapped to this build's indices).
        stance: The configuration's stance (one sample).
        qpos: (nq,) the configuration.
        index: Its index in the plan; ``source`` why this one, in words.
        blocking_primitive: The row's first primitive not planned ('' if none).
        blocking_stage: Where it failed; ``blocking_constraint``, ``blocking_detail``: what.
    """

    ladder: LadderSpec
    variant: HardwareVariant
    plan: Plan
    stance: Stance
    qpos: np.ndarray
    index: int
    source: str
    blocking_primitive: str
    blocking_stage: str
    blocking_constraint: str
    blocking_detail: str


def case_from_plan(plan: Plan, row: pd.Series | None = None) -> Case:
    """The configuration of a plan to explain (module docstring), with the row's blocking."""
    ladder = from_mapping(LadderSpec, plan.ladder, "plan.ladder")
    variant = from_mapping(HardwareVariant, plan.variant, "plan.variant")
    assert isinstance(ladder, LadderSpec) and isinstance(variant, HardwareVariant)
    fail = plan.first_failure()
    get = (lambda k, d: str(row[k])) if row is not None else (lambda k, d: d)
    constraint = get("blocking_constraint", fail.constraint if fail else "")
    detail = get("blocking_detail", fail.element if fail else "")
    primitive = get("blocking_primitive", fail.name if fail else "")
    stage = get("blocking_stage", fail.stage if fail else "")
    k = plan.qpos.shape[0] - 1
    s = int(plan.stance_id[k])
    stance = Stance(*(np.asarray(a)[s] for a in plan.stances))
    name = plan.stance_names[s]
    if primitive:
        source = (
            f"last planned configuration (#{k}, stance {name!r}): the plan stores planned "
            f"configurations only, no rejected sample of {primitive}"
        )
    else:
        source = f"last configuration of the plan (#{k}, stance {name!r})"
    return Case(
        ladder=ladder,
        variant=variant,
        plan=plan,
        stance=stance,
        qpos=np.asarray(plan.qpos[k], float),
        index=k,
        source=source,
        blocking_primitive=primitive,
        blocking_stage=stage,
        blocking_constraint=constraint,
        blocking_detail=detail,
    )


def load_case(folder: Path, row: pd.Series) -> Case:
    """Load a row's plan (``plan_path`` relative to the results folder) and pick its case.

    Raises:
        ConfigError: The row has no plan, or the plan does not load.
    """
    rel = str(row["plan_path"])
    if not rel:
        raise field_error(ConfigError, "results.plan_path", rel, "a saved plan (this row has none)")
    return case_from_plan(load_plan(folder / rel), row)


def margin_specs(
    engine: SensitivityEngine, case: Case
) -> tuple[MarginSpec | None, list[MarginSpec]]:
    """``(blocking margin or None, tightest margins)`` of a case.

    The blocking margin is the row's blocking constraint at its element (the named pair or
    joint; t* for equilibrium); None for constraints no hardware parameter enters (contact,
    a rung wrap, a time limit) or a run with nothing blocked.
    """
    tight: list[MarginSpec] = [
        MarginSpec("stability", None, "stability margin t*"),
        MarginSpec("env_collision", None, "tightest environment distance"),
        MarginSpec("self_collision", None, "tightest self distance"),
        MarginSpec("joint_limit", None, "tightest joint-limit margin"),
    ]
    hands = engine.gripped_subset(case.stance)
    if hands:
        tight.append(MarginSpec("grip_slack", hands, "tightest grip-cap slack"))
    c, detail = case.blocking_constraint, case.blocking_detail
    label = f"blocking margin ({c})"
    if c in ("env_collision", "self_collision"):
        kind: MarginKind = c  # type: ignore[assignment]
        names = [n.strip() for n in detail.split("/")]
        ids = engine.geom_ids(names)
        pairs = engine.ctx.env_pairs if kind == "env_collision" else engine.ctx.self_pairs
        both = tuple(
            int(i)
            for i in np.flatnonzero(
                np.isin(pairs.geom1, list(ids)) & np.isin(pairs.geom2, list(ids))
            )
        )
        return MarginSpec(kind, both or None, label), tight
    if c == "joint_limit":
        mj = engine.mj_model
        hit = tuple(
            i for i, j in enumerate(engine.ctx.hinge_ids) if mj.joint(int(j)).name == detail
        )
        return MarginSpec("joint_limit", hit or None, label), tight
    if c == "equilibrium":
        return MarginSpec("stability", None, label), tight
    return None, tight


@dataclass(frozen=True)
class Explanation:
    """What :func:`explain` found.

    Attributes:
        case: The configuration.
        blocking: The blocking margin's sensitivity (None: none that hardware enters).
        tightest: The tightest margins' sensitivities.
        parameters: The parameters differentiated.
    """

    case: Case
    blocking: MarginSensitivity | None
    tightest: list[MarginSensitivity]
    parameters: tuple[str, ...]


@functools.lru_cache(maxsize=2)
def engine_for(
    ladder: LadderSpec, variant: HardwareVariant, parameters: tuple[str, ...] = DEFAULT_PARAMETERS
) -> SensitivityEngine:
    """The :class:`SensitivityEngine` of a scene, kept for the process (its jitted check and
    forward derivative are traced once per scene, not once per explanation)."""
    return SensitivityEngine(ladder, variant, parameters)


def explain(case: Case, parameters: tuple[str, ...] = DEFAULT_PARAMETERS) -> Explanation:
    """Sensitivities of a case's blocking and tightest margins (:func:`engine_for`'s engine)."""
    engine = engine_for(case.ladder, case.variant, tuple(parameters))
    plan = stances_in(case.plan, engine.mj_model)
    s = int(plan.stance_id[case.index])
    stance = Stance(*(np.asarray(a)[s] for a in plan.stances))
    case = Case(**{**case.__dict__, "plan": plan, "stance": stance})
    blocking, tight = margin_specs(engine, case)
    specs = ([blocking] if blocking is not None else []) + tight
    found = engine.sensitivity(case.stance, case.qpos, specs)
    return Explanation(
        case=case,
        blocking=found[0] if blocking is not None else None,
        tightest=found[1:] if blocking is not None else found,
        parameters=tuple(parameters),
    )


# A margin gain over one design step below this (relative to max(1, |margin|), in the margin's
# unit) is rounding, not an effect (t*'s derivatives w.r.t. a parameter that does not enter a
# binding row come out ~1e-13, a grip slack's w.r.t. the joint torques ~1e-8 N).
GAIN_FLOOR = 1e-9


def relaxing_change(ms: MarginSensitivity, name: str) -> tuple[float, float]:
    """``(signed design step that raises the margin, gain of the margin over it)``: the
    direction of the parameter that relaxes it, one design step long (0, 0 if flat: a gain
    below :data:`GAIN_FLOOR` x max(1, |margin|))."""
    d = ms.derivatives[name].autodiff
    step = PARAMETERS[name].design_step
    if abs(d) * step < GAIN_FLOOR * max(1.0, abs(ms.value)):
        return 0.0, 0.0
    return float(np.sign(d)) * step, abs(d) * step


def best_parameter(ms: MarginSensitivity) -> str | None:
    """The parameter whose design step relaxes the margin most (None if none moves it)."""
    gains = {p: relaxing_change(ms, p)[1] for p in ms.derivatives}
    best = max(gains, key=lambda p: gains[p], default=None)
    return best if best is not None and gains[best] > 0 else None


def _fmt(x: float) -> str:
    return f"{x:+.6g}"


def format_margin(ms: MarginSensitivity) -> list[str]:
    """A margin's lines: value, element, per parameter autodiff vs FD and the relaxing change."""
    lines = [f"{ms.spec.label}: {ms.element} = {ms.value:.6g} {ms.unit}"]
    for name, d in ms.derivatives.items():
        per = f"{ms.unit}/{d.unit}"
        step, gain = relaxing_change(ms, name)
        relax = (
            "no effect"
            if gain == 0
            else f"relax: {name} {_fmt(step)} {d.unit} -> {_fmt(gain)} {ms.unit}"
        )
        extra = f", through IPM iterates {_fmt(d.ipm)}" if d.ipm is not None else ""
        side = " one-sided" if d.one_sided else ""
        lines.append(
            f"  d/d {name}: {_fmt(d.autodiff)} {per} (autodiff{extra}), "
            f"{_fmt(d.finite_difference)} {per} (FD{side}, h={d.step:g} {d.unit}); {relax}"
        )
    best = best_parameter(ms)
    if best is not None:
        step, gain = relaxing_change(ms, best)
        lines.append(
            f"  most per design step: {best} {_fmt(step)} {PARAMETERS[best].unit} "
            f"-> margin {_fmt(gain)} {ms.unit}"
        )
    else:
        lines.append("  no hardware parameter moves it here")
    return lines


def format_explanation(ex: Explanation, row_text: str = "") -> str:
    """The text ``ladderjax explain`` prints."""
    c = ex.case
    lines = [row_text] if row_text else []
    if c.blocking_primitive:
        what = ": ".join(p for p in (c.blocking_constraint, c.blocking_detail) if p)
        lines.append(
            f"blocked at {c.blocking_primitive} ({c.blocking_stage or '?'}) by {what or '?'}"
        )
    else:
        lines.append("nothing blocked: every primitive planned")
    lines.append(f"configuration: {c.source}")
    if ex.blocking is not None:
        lines += format_margin(ex.blocking)
    elif c.blocking_primitive:
        lines.append(
            f"blocking constraint {c.blocking_constraint or '?'}: no hardware parameter enters it"
        )
    lines.append("tightest margins:")
    for ms in ex.tightest:
        lines += ["  " + line for line in format_margin(ms)]
    first = ex.blocking or (ex.tightest[0] if ex.tightest else None)
    if first is not None:
        affine = ", ".join(f"{p} {d.affine_error:.1g}" for p, d in first.derivatives.items())
        lines.append(
            "field tangents from the variant build at theta +- h; largest relative second "
            f"difference of the fields the check reads (0 = affine, exact): {affine}"
        )
    return "\n".join(lines)
