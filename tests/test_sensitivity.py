"""Sensitivities of the check's margins to hardware parameters (issue 22, item 4).

On the stored plans' configurations (tests/data): the autodiff derivative of a margin equals a
central finite difference of the same margin, recomputed by building the variant at theta +- h
through the normal variant path and running the normal check, to 1e-4 relative: the leg-pitch
limit and the shin thickness on ``plan_place_hands`` (its last planned configuration), the
grip-cap slack w.r.t. the finger torque and t* and the slack w.r.t. the torso payload on
``hold_lean_back`` (where the hands must pull), and t* w.r.t. the finger torque there at weaker
fingers (where the grip cap binds). The field tangents of those parameters are affine (exact);
the margins' values equal the normal check's. ``ladderjax explain`` on a one-row results folder
prints the library's numbers; a missing row or variant is one line.

Both plans are of one scene (75 deg / 0.25 m, stock), so one engine (one compile of the check
and one of its forward derivative) serves the module; the weak-finger variant has the same
structure, so its programs are the same (traced again, compiled once through JAX's cache).
"""

from __future__ import annotations

import re
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ladderjax.cli import main
from ladderjax.feasibility.holds import Stance
from ladderjax.planner.plan import stances_in
from ladderjax.planner.plan_file import load_plan
from ladderjax.report.results_file import write_results
from ladderjax.report.table import PLAN_COLUMNS
from ladderjax.robot.names import LEG_PITCH_JOINTS, SHIN_GEOMS
from ladderjax.sensitivity.evaluate import MarginSensitivity, MarginSpec, SensitivityEngine
from ladderjax.sensitivity.explain import Case, case_from_plan, engine_for, margin_specs
from ladderjax.sensitivity.parameters import DEFAULT_PARAMETERS

DATA = Path(__file__).parent / "data"
REL_TOL = 1e-4
WEAK_FINGER_NM = 0.25


def _case(engine: SensitivityEngine, name: str) -> Case:
    case = case_from_plan(load_plan(DATA / name))
    plan = stances_in(case.plan, engine.mj_model)
    s = int(plan.stance_id[case.index])
    stance = Stance(*(np.asarray(a)[s] for a in plan.stances))
    return Case(**{**case.__dict__, "plan": plan, "stance": stance})


class Setup:
    def __init__(self) -> None:
        hands = case_from_plan(load_plan(DATA / "plan_place_hands"))
        # The process's engine of this scene: the explain command below reuses it.
        self.engine = engine_for(hands.ladder, hands.variant, DEFAULT_PARAMETERS)
        e = self.engine
        self.hands = _case(e, "plan_place_hands")
        self.hold = _case(e, "hold_lean_back")
        mj = e.mj_model
        pitch = tuple(
            i for i, j in enumerate(e.ctx.hinge_ids) if mj.joint(int(j)).name in LEG_PITCH_JOINTS
        )
        shins = e.geom_ids(SHIN_GEOMS)
        ladder = {g for g in range(mj.ngeom) if mj.geom(g).name.startswith("ladder_")}
        env = e.ctx.env_pairs
        front = tuple(
            int(i)
            for i in range(env.geom1.shape[0])
            if {int(env.geom1[i]), int(env.geom2[i])} & shins
            and {int(env.geom1[i]), int(env.geom2[i])} & ladder
        )
        self.hand_specs = [
            MarginSpec("joint_limit", pitch, "tightest leg-pitch joint"),
            MarginSpec("env_collision", front, "shin vs ladder"),
            MarginSpec("self_collision", e.geom_subset("self_collision", shins), "shin vs robot"),
            MarginSpec("joint_limit", None, "tightest joint"),
            MarginSpec("env_collision", None, "tightest env"),
            MarginSpec("self_collision", None, "tightest self"),
        ]
        self.hands_out = e.sensitivity(self.hands.stance, self.hands.qpos, self.hand_specs)
        self.hold_specs = [
            MarginSpec("stability", None, "t*"),
            MarginSpec("grip_slack", e.gripped_subset(self.hold.stance), "grip slack"),
        ]
        self.hold_out = e.sensitivity(self.hold.stance, self.hold.qpos, self.hold_specs)
        # Weaker fingers (0.25 N m: a 29 N cap per hand, under the ~32 N the lean-back needs):
        # there the grip cap binds t*. Same structure: the compiled programs are reused.
        weak = replace(hands.variant, name="weak_fingers", finger_torque_nm=WEAK_FINGER_NM)
        self.weak = engine_for(hands.ladder, weak, DEFAULT_PARAMETERS)
        held = _case(self.weak, "hold_lean_back")
        specs = [
            MarginSpec("stability", None, "t*"),
            MarginSpec("grip_slack", self.weak.gripped_subset(held.stance), "grip slack"),
        ]
        self.weak_out = self.weak.sensitivity(held.stance, held.qpos, specs)


@pytest.fixture(scope="module")
def setup() -> Setup:
    return Setup()


def _rel(ms: MarginSensitivity, name: str) -> float:
    return ms.derivatives[name].relative_error


def test_margin_values_equal_the_check(setup: Setup) -> None:
    """The margins' own composition gives the normal check's values (same pieces, same LP)."""
    e = setup.engine
    for case in (setup.hands, setup.hold):
        ref = e.margin_vectors(case.stance, case.qpos)
        values = e.autodiff_values(case.stance, case.qpos)
        np.testing.assert_allclose(float(values.stability), ref["stability"][0], atol=1e-12)
        np.testing.assert_allclose(float(values.stability_ipm), ref["stability"][0], atol=1e-12)
        np.testing.assert_allclose(values.env_distance_m, ref["env_collision"], atol=1e-12)
        np.testing.assert_allclose(values.self_distance_m, ref["self_collision"], atol=1e-12)
        np.testing.assert_allclose(values.joint_margin_rad, ref["joint_limit"], atol=1e-12)
        hands = list(e.gripped_subset(case.stance))
        np.testing.assert_allclose(
            np.asarray(values.grip_slack_n)[hands], ref["grip_slack"][hands], atol=1e-6
        )


def test_field_tangents_are_affine(setup: Setup) -> None:
    """The edits the check reads are affine in each parameter: the field difference is exact."""
    e = setup.engine
    changed = {p: set(e.tangents[p].fields) for p in e.parameters}
    assert {"jnt_range"} <= changed["leg_pitch_extra_deg"]
    assert {"geom_size", "geom_pos"} <= changed["shin_thickness_delta_m"]
    assert "actuator_forcerange" in changed["finger_torque_nm"]
    assert {"body_mass", "body_subtreemass"} <= changed["torso_payload_kg"]
    for p in e.parameters:
        assert e.affine_error(p) < 1e-9, (p, e.tangents[p].affine_error)


def test_leg_pitch_limit_matches_finite_difference(setup: Setup) -> None:
    pitch, _, _, tightest_joint, _, _ = setup.hands_out
    d = pitch.derivatives["leg_pitch_extra_deg"]
    assert abs(d.finite_difference) > 1e-3  # the tightest pitch joint is at a widened end
    assert not d.one_sided
    assert _rel(pitch, "leg_pitch_extra_deg") < REL_TOL, d
    # The other parameters do not move a joint limit, and agree on that too.
    for p in ("shin_thickness_delta_m", "finger_torque_nm"):
        assert pitch.derivatives[p].autodiff == 0.0
        assert abs(pitch.derivatives[p].finite_difference) < 1e-12
    assert _rel(tightest_joint, "leg_pitch_extra_deg") < REL_TOL


def test_shin_thickness_matches_finite_difference(setup: Setup) -> None:
    _, shin_ladder, shin_self, _, env, selfc = setup.hands_out
    d = shin_ladder.derivatives["shin_thickness_delta_m"]
    # The rungs are in front of the shins: a thicker shin (its front face forward) is closer.
    assert d.finite_difference < -0.1, (shin_ladder.element, d)
    assert not d.one_sided
    assert _rel(shin_ladder, "shin_thickness_delta_m") < REL_TOL, (shin_ladder.element, d)
    # Where the front face is not the closest feature the derivative is 0, and both say so.
    for ms in (shin_self, env, selfc):
        d = ms.derivatives["shin_thickness_delta_m"]
        assert abs(d.autodiff - d.finite_difference) <= REL_TOL * abs(d.finite_difference) + 1e-9


def test_stability_by_link_mass_and_grip_slack_by_finger_torque(setup: Setup) -> None:
    """t* w.r.t. the torso payload (a link mass) by the LP's dual solution and through the IPM
    iterates; the grip-cap slack w.r.t. the finger torque. (t* itself does not depend on the
    finger torque at these configurations: the grip cap does not bind, slack ~60 N.)"""
    tstar, grip = setup.hold_out
    assert setup.engine.gripped_subset(setup.hold.stance)  # the hands grip
    p = tstar.derivatives["torso_payload_kg"]
    assert p.one_sided  # the payload is at its bound 0: one-sided second-order stencil
    assert abs(p.finite_difference) > 1e-6
    assert _rel(tstar, "torso_payload_kg") < REL_TOL, p
    assert p.ipm is not None and abs(p.ipm - p.finite_difference) < REL_TOL * abs(p.autodiff)
    for name in ("leg_pitch_extra_deg", "shin_thickness_delta_m"):
        assert tstar.derivatives[name].autodiff == 0.0
    g = grip.derivatives["finger_torque_nm"]
    assert abs(g.finite_difference) > 1.0
    assert _rel(grip, "finger_torque_nm") < REL_TOL, g
    q = grip.derivatives["torso_payload_kg"]
    assert abs(q.finite_difference) > 1e-2
    assert _rel(grip, "torso_payload_kg") < REL_TOL, q


def test_stability_by_finger_torque_where_the_grip_binds(setup: Setup) -> None:
    """With weak fingers the grip cap binds t*: t*'s derivative w.r.t. the finger torque by the
    dual solution and through the IPM iterates, against the finite difference."""
    tstar, grip = setup.weak_out
    d = tstar.derivatives["finger_torque_nm"]
    assert d.finite_difference > 1e-2  # stronger fingers, larger margin
    assert _rel(tstar, "finger_torque_nm") < REL_TOL, d
    assert d.ipm is not None and abs(d.ipm - d.finite_difference) < REL_TOL * d.finite_difference
    g = grip.derivatives["finger_torque_nm"]
    assert abs(g.finite_difference) > 0.1
    assert _rel(grip, "finger_torque_nm") < REL_TOL, g


def _row(case: Case, plan_path: str) -> dict[str, object]:
    defaults = {"str": "", "float": 0.0, "int": 0, "bool": False}
    row: dict[str, object] = {c.name: defaults[c.kind] for c in PLAN_COLUMNS}
    n = case.plan.n_planned
    row.update({k: float(v) for k, v in case.plan.variant.items() if k != "name"})
    row.update(
        variant=case.variant.name,
        incline_deg=float(case.ladder.incline_deg),
        rung_spacing_m=float(case.ladder.rung_spacing_m),
        seed=case.plan.seed,
        n_planned=n,
        mounted=n >= 3,
        fully_solved=n >= 7,
        plan_time_s=1.0,
        attempts=case.plan.attempts,
        blocking_primitive=case.blocking_primitive,
        blocking_stage=case.blocking_stage,
        blocking_constraint=case.blocking_constraint,
        blocking_detail=case.blocking_detail,
        plan_path=plan_path,
    )
    return row


def _numbers(line: str) -> tuple[float, float]:
    """(autodiff, FD) of a printed ``d/d <parameter>:`` line."""
    m = re.search(r"d/d \S+: (\S+) .*?\(autodiff.*?\), (\S+) ", line)
    assert m, line
    return float(m.group(1)), float(m.group(2))


def test_explain_prints_the_library_numbers(
    setup: Setup, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = setup.hands
    plans = tmp_path / "plans"
    plans.mkdir()
    for suffix in (".npz", ".json"):
        shutil.copy(DATA / f"plan_place_hands{suffix}", plans / f"p0{suffix}")
    write_results(pd.DataFrame([_row(case, "plans/p0")]), tmp_path / "results.csv")
    args = ["explain", str(tmp_path), "--variant", "stock", "--incline", "75", "--spacing", "0.25"]
    assert main(args) == 0
    out = capsys.readouterr().out
    blocking, tight = margin_specs(setup.engine, case)
    assert blocking is not None and blocking.kind == "env_collision"
    assert blocking.subset is not None  # the row's pair, found by its geom names
    refs = setup.engine.sensitivity(case.stance, case.qpos, [blocking, *tight])
    lines = [line.strip() for line in out.splitlines()]
    moved = 0
    for ref in refs:
        head = lines.index(f"{ref.spec.label}: {ref.element} = {ref.value:.6g} {ref.unit}")
        for name, line in zip(DEFAULT_PARAMETERS, lines[head + 1 :], strict=False):
            assert line.startswith(f"d/d {name}:"), line
            ad, fd = _numbers(line)
            d = ref.derivatives[name]
            assert ad == pytest.approx(d.autodiff, rel=1e-5, abs=1e-15)
            assert fd == pytest.approx(d.finite_difference, rel=1e-5, abs=1e-15)
            moved += abs(d.autodiff) > 1e-3
    assert moved >= 2  # the leg-pitch joint margin, the grip slack: numbers that are not 0
    assert "last planned configuration" in out
    assert "tightest margins:" in out


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--variant", "nope", "--incline", "75", "--spacing", "0.25"], "--variant"),
        (["--variant", "stock", "--incline", "60", "--spacing", "0.25"], "--incline/--spacing"),
        (["--variant", "stock", "--incline", "75", "--spacing", "0.25", "--seed", "3"], "--seed"),
    ],
)
def test_explain_missing_row_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], named: str
) -> None:
    case = case_from_plan(load_plan(DATA / "plan_place_hands"))
    write_results(pd.DataFrame([_row(case, "plans/p0")]), tmp_path / "results.csv")
    assert main(["explain", str(tmp_path), *flags]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and named in err, err
