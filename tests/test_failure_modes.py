"""First failure modes of rollouts (ladderjax.physics.failure), their columns and report counts.

The classifier is checked on synthetic traces (one per mode, each pinned to its primitive and
time, so a wrong mode, order or threshold fails it) and on real MuJoCo C rollouts of the stored
plans of ``tests/data``, whose mode is checked against the rollout's own measured quantities:
the named quantity is over its threshold at the mode's record, and no failure criterion was
crossed before it.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ladderjax.errors import ConfigError, SpecError
from ladderjax.physics import failure as fm
from ladderjax.physics.failure import (
    FailureMode,
    FailureThresholds,
    FailureTrace,
    WindowTrace,
    first_failure,
)
from ladderjax.physics.settings import PhysicsSettings, Thresholds
from ladderjax.physics.validate import Rollout, rollout_plans
from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.report import read_results, summary_markdown, validate_results
from ladderjax.report.failures import failure_counts
from ladderjax.report.table import FAILURE_MODES, GRIP_SETTINGS, NO_PLAN, column, failure_column
from ladderjax.sweep.rows import failure_values
from ladderjax.variants.hardware import HardwareVariant

DATA = Path(__file__).parent / "data"
OLD_GRIP_TABLE = Path(__file__).parents[1] / "docs" / "default_sweep_s15_grip" / "results_grip.csv"
TH = Thresholds()
LIMITS = FailureThresholds()
DT = 0.1
N = 101  # records at 0.0 .. 10.0 s
# Two windows: placeHands (both hands move, the feet hold), placeLFoot (the left foot moves).
WINDOWS = (("placeHands", 0.5, 5.0), ("placeLFoot", 5.0, 10.0))
WEAK = HardwareVariant(name="weak_joints", joint_torque_scale=0.05)
WEAK_GRIP = HardwareVariant(name="grip0.05", finger_torque_nm=0.05, thumb_torque_nm=0.1)
HOLD_SETTINGS = PhysicsSettings(primitive_duration_s=None, end_hold_s=2.0)


# ---------------------------------------------------------------- synthetic traces


def _t() -> np.ndarray:
    return np.round(np.arange(N) * DT, 9)


def _rec(t_s: float) -> int:
    return round(t_s / DT)


def _quiet(**changes: object) -> FailureTrace:
    """A rollout where nothing fails: zero slips and errors, the torso on its plan."""
    t = _t()

    def slip(start: float, end: float) -> np.ndarray:
        return np.where((t >= start - 1e-9) & (t <= end + 1e-9), 0.0, np.nan)

    (n0, s0, e0), (n1, s1, e1) = WINDOWS
    windows = (
        WindowTrace(
            n0,
            0,
            s0,
            e0,
            {"left_foot": slip(s0, e0), "right_foot": slip(s0, e0)},
            {"left_hand": 0.005, "right_hand": 0.005},
        ),
        WindowTrace(
            n1,
            0,
            s1,
            e1,
            {
                "left_hand": slip(s1, e1),
                "right_hand": slip(s1, e1),
                "right_foot": slip(s1, e1),
            },
            {"left_foot": 0.01},
        ),
    )
    trace = FailureTrace(
        t_s=t,
        finite=np.ones(N, dtype=bool),
        torso_drop_m=np.zeros(N),
        torso_tilt_deg=np.zeros(N),
        pitch_back_deg=np.zeros(N),
        away_m=np.zeros(N),
        lower_leg_force_n=np.zeros(N),
        lower_leg_push_n=np.zeros(N),
        lower_leg_pair=("",) * N,
        other_unplanned_n=np.zeros(N),
        other_unplanned_pair=("",) * N,
        windows=windows,
        duration_s=10.0,
    )
    return trace._replace(**changes)


def _ramp(values: np.ndarray, from_s: float, value: float) -> np.ndarray:
    out = np.array(values, dtype=float)
    out[_rec(from_s) :] = value
    return out


def _with_slip(trace: FailureTrace, w: int, limb: str, from_s: float, m: float) -> FailureTrace:
    win = trace.windows[w]
    series = win.slip_m[limb].copy()
    inside = ~np.isnan(series)
    series[(np.arange(N) >= _rec(from_s)) & inside] = m
    slips = {**win.slip_m, limb: series}
    windows = list(trace.windows)
    windows[w] = win._replace(slip_m=slips)
    return trace._replace(windows=tuple(windows))


def _with_reach(trace: FailureTrace, w: int, limb: str, m: float) -> FailureTrace:
    windows = list(trace.windows)
    windows[w] = windows[w]._replace(reach_error_m={**windows[w].reach_error_m, limb: m})
    return trace._replace(windows=tuple(windows))


def _mode(trace: FailureTrace) -> tuple[str, str, float]:
    f = first_failure(trace, TH, LIMITS)
    return f.mode, f.primitive, f.time_s


def test_quiet_trace_completes() -> None:
    f = first_failure(_quiet(), TH, LIMITS)
    assert f.mode == fm.COMPLETED and f.primitive == "" and math.isnan(f.time_s)
    assert f.label == "completed"


def test_foot_slip_is_named_where_it_crossed_the_tolerance() -> None:
    trace = _with_slip(_quiet(), 1, "right_foot", 7.0, 0.05)
    trace = _with_reach(trace, 1, "left_foot", 0.2)  # a miss too, later (at the window's end)
    f = first_failure(trace, TH, LIMITS)
    assert (f.mode, f.primitive, f.cycle) == (fm.FOOT_SLIPPED, "placeLFoot", 0)
    assert f.time_s == pytest.approx(7.0) and "right_foot slipped 0.050 m" in f.detail
    # The hold tolerance is not loosened: exactly 0.03 m holds, just over it slips.
    assert _mode(_with_slip(_quiet(), 1, "right_foot", 7.0, TH.slip_m))[0] == fm.COMPLETED
    assert _mode(_with_slip(_quiet(), 1, "right_foot", 7.0, TH.slip_m + 1e-4))[0] == (
        fm.FOOT_SLIPPED
    )


def test_hand_slip_and_the_earlier_of_two_slips() -> None:
    trace = _with_slip(_quiet(), 1, "left_hand", 6.0, 0.04)
    assert _mode(trace) == (fm.HAND_SLIPPED, "placeLFoot", pytest.approx(6.0))
    later_foot = _with_slip(trace, 1, "right_foot", 6.5, 0.2)
    assert _mode(later_foot)[0] == fm.HAND_SLIPPED
    earlier_foot = _with_slip(trace, 1, "right_foot", 5.5, 0.2)
    assert _mode(earlier_foot) == (fm.FOOT_SLIPPED, "placeLFoot", pytest.approx(5.5))
    # A slip in the first window (the feet under placeHands) comes before the second's.
    first = _with_slip(earlier_foot, 0, "left_foot", 2.0, 0.1)
    assert _mode(first) == (fm.FOOT_SLIPPED, "placeHands", pytest.approx(2.0))


def test_landing_off_target_is_seen_at_the_primitive_end() -> None:
    trace = _with_reach(_quiet(), 0, "right_hand", 0.05)
    f = first_failure(trace, TH, LIMITS)
    assert (f.mode, f.primitive) == (fm.LANDED_OFF_TARGET, "placeHands")
    assert f.time_s == pytest.approx(5.0) and "right_hand missed its hold by 0.050 m" in f.detail
    assert _mode(_with_reach(_quiet(), 0, "right_hand", TH.reach_m))[0] == fm.COMPLETED
    # A reach error that is not a number is a miss, never a hold made.
    assert _mode(_with_reach(_quiet(), 1, "left_foot", math.nan))[0] == fm.LANDED_OFF_TARGET


def test_lower_leg_on_the_ladder_comes_before_the_miss_it_causes() -> None:
    force = _ramp(np.zeros(N), 6.5, 60.0)  # the knee on a rung (normal force)
    push = _ramp(np.zeros(N), 6.5, 25.0)  # the part of the ladder's force pushing it away
    pairs = tuple("Body_LKP_shin0 / ladder_rung2" if f >= 65 else "" for f in range(N))
    hit = _with_reach(
        _quiet(lower_leg_force_n=force, lower_leg_push_n=push, lower_leg_pair=pairs),
        1,
        "left_foot",
        0.08,
    )
    f = first_failure(hit, TH, LIMITS)
    assert (f.mode, f.primitive) == (fm.LOWER_LEG_ON_LADDER, "placeLFoot")
    assert f.time_s == pytest.approx(6.5)
    assert f.detail == (
        "Body_LKP_shin0 / ladder_rung2 hit with 60 N (>= 20 N; +25 N along the ladder's outward "
        "normal)"
    )
    # At one record the hit comes before the tipping it brings.
    tipping = hit._replace(pitch_back_deg=_ramp(np.zeros(N), 6.5, 30.0))
    assert _mode(tipping) == (fm.LOWER_LEG_ON_LADDER, "placeLFoot", pytest.approx(6.5))
    # Under the force threshold it is a touch, not a hit: the miss is the failure.
    light = hit._replace(lower_leg_force_n=force * (LIMITS.lower_leg_force_n - 1) / 60.0)
    assert _mode(light) == (fm.LANDED_OFF_TARGET, "placeLFoot", pytest.approx(10.0))
    # A hit that fails nothing is no failure (the onsets never fail a rollout alone).
    assert _mode(_with_reach(hit, 1, "left_foot", 0.0))[0] == fm.COMPLETED
    # A hit in an earlier, completed primitive does not name a later failure.
    earlier = hit._replace(lower_leg_force_n=_ramp(np.zeros(N), 2.0, 50.0) * (_t() < 4.0))
    assert _mode(earlier)[0] == fm.LANDED_OFF_TARGET
    # With a finite unplanned-contact limit the contact itself fails the primitive.
    strict = dataclasses.replace(TH, unplanned_force_n=40.0)
    f = first_failure(hit, strict, LIMITS)
    assert (f.mode, f.time_s) == (fm.LOWER_LEG_ON_LADDER, pytest.approx(6.5))
    assert f.detail.startswith("unplanned contact Body_LKP_shin0 / ladder_rung2 (60 N > 40.0 N)")


def test_tipping_back_before_a_hand_slips() -> None:
    pitch = _ramp(np.zeros(N), 7.5, LIMITS.tip_pitch_deg + 5.0)
    trace = _with_slip(_quiet(pitch_back_deg=pitch), 1, "left_hand", 8.0, 0.2)
    assert _mode(trace) == (fm.TIPPED_BACK, "placeLFoot", pytest.approx(7.5))
    away = _ramp(np.zeros(N), 7.0, LIMITS.tip_away_m + 0.01)
    assert _mode(trace._replace(away_m=away))[2] == pytest.approx(7.0)
    # At one record the tipping comes before the slip it brings.
    same = _with_slip(trace, 1, "left_hand", 7.5, 0.2)
    assert _mode(same) == (fm.TIPPED_BACK, "placeLFoot", pytest.approx(7.5))
    # Pitching forward (toward the ladder) is not tipping back.
    assert _mode(trace._replace(pitch_back_deg=-pitch))[0] == fm.HAND_SLIPPED
    # Onsets are looked for in the failing primitive only, up to its failure.
    after = _with_slip(_quiet(pitch_back_deg=_ramp(np.zeros(N), 8.5, 30.0)), 1, "left_hand", 8.0, 1)
    assert _mode(after)[0] == fm.HAND_SLIPPED


def test_a_fall_backwards_is_tipping_a_fall_forward_is_other() -> None:
    drop = _ramp(np.zeros(N), 3.0, TH.fall_drop_m + 0.1)
    back = _quiet(torso_drop_m=drop, away_m=_ramp(np.zeros(N), 3.0, 0.05))
    f = first_failure(back, TH, LIMITS)
    assert (f.mode, f.primitive, f.time_s) == (fm.TIPPED_BACK, "placeHands", pytest.approx(3.0))
    assert f.detail.startswith("fell")
    forward = back._replace(away_m=-back.away_m, pitch_back_deg=np.full(N, -5.0))
    assert _mode(forward) == (fm.OTHER, "placeHands", pytest.approx(3.0))
    # A record on a window's edge belongs to the window (the first whose records include it,
    # as the outcome's windows do): its start, and the end it shares with the next.
    for at_s in (0.5, 5.0):
        edge = _quiet(torso_drop_m=_ramp(np.zeros(N), at_s, 1.0), away_m=np.full(N, 0.01))
        assert _mode(edge) == (fm.TIPPED_BACK, "placeHands", pytest.approx(at_s))
    # Unless it is before the first: then no primitive is named.
    settle = _quiet(torso_drop_m=_ramp(np.zeros(N), 0.4, 1.0), away_m=np.full(N, 0.01))
    assert _mode(settle) == (fm.TIPPED_BACK, "", pytest.approx(0.4))


def test_nan_and_blow_up_are_unstable_never_completed() -> None:
    finite = np.ones(N, dtype=bool)
    finite[_rec(3.0) :] = False
    nan = np.where(finite, 0.0, np.nan)
    trace = _quiet(finite=finite, torso_drop_m=nan, torso_tilt_deg=nan, away_m=nan)
    trace = _with_slip(trace, 0, "left_foot", 3.0, math.nan)
    assert _mode(trace) == (fm.UNSTABLE, "placeHands", pytest.approx(3.0))
    # In the settling before the first primitive: no primitive named.
    early = np.ones(N, dtype=bool)
    early[_rec(0.2) :] = False
    assert _mode(_quiet(finite=early)) == (fm.UNSTABLE, "", pytest.approx(0.2))
    # At one record a blow-up comes first.
    slip = _with_slip(_quiet(finite=finite), 0, "left_foot", 3.0, 0.5)
    assert _mode(slip)[0] == fm.UNSTABLE


def test_cut_short_or_broken_plans_are_other() -> None:
    short = _quiet(duration_s=12.0)
    f = first_failure(short, TH, LIMITS)
    assert f.mode == fm.OTHER and f.time_s == pytest.approx(10.0) and "simulated" in f.detail
    broken = first_failure(_quiet(plan_fault="the plan holds a non-finite value in t_s"), TH)
    assert broken.mode == fm.OTHER and math.isnan(broken.time_s) and "t_s" in broken.detail
    # A broken plan whose rollout also saw a failure gets the failure (first in time).
    both = _with_slip(_quiet(plan_fault="broken"), 0, "left_foot", 2.0, 0.1)
    assert _mode(both)[0] == fm.FOOT_SLIPPED


def test_modes_and_thresholds_are_checked() -> None:
    assert tuple(fm.FAILURE_MODES) == FAILURE_MODES  # the report's copy of the names
    assert set(fm.PRECEDENCE) == set(fm.FAILURE_MODES) - {fm.COMPLETED}
    with pytest.raises(SpecError):
        FailureMode("fell_over")
    with pytest.raises(SpecError, match=r"failure\.tip_pitch_deg"):
        FailureThresholds(tip_pitch_deg=math.nan)
    with pytest.raises(SpecError, match=r"failure\.lower_leg_force_n"):
        FailureThresholds(lower_leg_force_n=-1.0)


# ---------------------------------------------------------------- real rollouts (MuJoCo C)


@pytest.fixture(scope="module")
def place_hands() -> Plan:
    return load_plan(DATA / "plan_place_hands")


@pytest.fixture(scope="module")
def hold() -> Plan:
    return load_plan(DATA / "hold_lean_back")


def _roll(plan: Plan, variant: HardwareVariant | None, settings: PhysicsSettings) -> Rollout:
    return rollout_plans([plan], None if variant is None else [variant], settings)[0][0]


def _check_against_trace(f: FailureMode, trace: FailureTrace, th: Thresholds) -> None:
    """The named quantity is over its threshold at the mode's record, and no failure criterion
    (divergence, fall, slip, miss) was crossed at an earlier record."""
    t = trace.t_s
    i = int(np.flatnonzero(np.isclose(t, f.time_s))[0])
    win = next(w for w in trace.windows if w.name == f.primitive and w.cycle == f.cycle)
    slips = {limb: s[i] for limb, s in win.slip_m.items()}
    fell = trace.torso_drop_m[i] > th.fall_drop_m or trace.torso_tilt_deg[i] > th.fall_tilt_deg
    if f.mode == fm.UNSTABLE:
        assert not trace.finite[i] and (i == 0 or trace.finite[i - 1])
    elif f.mode == fm.TIPPED_BACK:
        tipped = trace.pitch_back_deg[i] > LIMITS.tip_pitch_deg
        tipped |= trace.away_m[i] > LIMITS.tip_away_m
        assert tipped or (fell and (trace.pitch_back_deg[i] > 0 or trace.away_m[i] > 0))
    elif f.mode == fm.LOWER_LEG_ON_LADDER:
        assert trace.lower_leg_force_n[i] >= LIMITS.lower_leg_force_n
        assert (
            i == 0
            or trace.lower_leg_force_n[i - 1] < LIMITS.lower_leg_force_n
            or (trace.t_s[i - 1] < win.start_s - 1e-9)
        )
    elif f.mode in (fm.HAND_SLIPPED, fm.FOOT_SLIPPED):
        limb = "hand" if f.mode == fm.HAND_SLIPPED else "foot"
        assert any(s > th.slip_m for name, s in slips.items() if name.endswith(limb))
    elif f.mode == fm.LANDED_OFF_TARGET:
        assert i == int(np.flatnonzero(t <= win.end_s + 1e-9)[-1])
        assert max(win.reach_error_m.values()) > th.reach_m
    else:
        pytest.fail(f"unexpected mode {f.mode} for a rollout: {f.detail}")
    before = slice(0, i)
    assert trace.finite[before].all()
    assert (trace.torso_drop_m[before] <= th.fall_drop_m).all()
    assert (trace.torso_tilt_deg[before] <= th.fall_tilt_deg).all()
    for w in trace.windows:
        for s in w.slip_m.values():
            assert not (s[before] > th.slip_m).any()
        if w.end_s < f.time_s - 1e-9:
            assert max(w.reach_error_m.values(), default=0.0) <= th.reach_m


def test_completed_rollout_is_completed_by_its_measures(place_hands: Plan) -> None:
    settings = PhysicsSettings()
    roll = _roll(place_hands, None, settings)
    o, trace = roll.measure(settings), roll.trace(settings)
    assert o.success and o.failure.mode == fm.COMPLETED
    assert first_failure(trace, settings.thresholds) == o.failure
    th = settings.thresholds
    assert trace.finite.all()
    for w in trace.windows:
        assert max(np.nanmax(s) for s in w.slip_m.values()) <= th.slip_m
        assert max(w.reach_error_m.values()) <= th.reach_m
    assert np.nanmax(trace.torso_drop_m) <= th.fall_drop_m


@pytest.mark.parametrize(
    ("plan_name", "variant", "settings"),
    [
        ("place_hands", WEAK, PhysicsSettings()),  # 5% joint torques: the robot collapses
        ("hold", WEAK_GRIP, HOLD_SETTINGS),  # 0.05 N m fingers on the lean-back hold
    ],
)
def test_failed_rollout_mode_matches_its_measures(request, plan_name, variant, settings) -> None:
    roll = _roll(request.getfixturevalue(plan_name), variant, settings)
    o, trace = roll.measure(settings), roll.trace(settings)
    assert not o.success
    f = o.failure
    assert f == first_failure(trace, settings.thresholds)
    assert f.mode not in (fm.COMPLETED, fm.OTHER), f
    _check_against_trace(f, trace, settings.thresholds)
    # In the primitive the outcome failed first (the free-text reason's).
    bad = o.primitives[o.primitives_completed]
    assert (f.primitive, f.cycle) == (bad.name, bad.cycle)
    assert o.reason.startswith(f"{bad.name}[{bad.cycle}]")
    # The columns of the tables carry it.
    values = failure_values("grip_real", o)
    assert values == {
        "grip_real_failure_mode": f.mode,
        "grip_real_failure_primitive": f.primitive,
        "grip_real_failure_s": f.time_s,
    }


def test_nan_rollout_is_unstable(place_hands: Plan) -> None:
    settings = PhysicsSettings(horizon_s=3.0)
    roll = _roll(place_hands, None, settings)
    traj = roll.trajectory
    k = int(np.searchsorted(traj.t_s, 1.5))
    qpos = traj.qpos.copy()
    qpos[k:, 0] = np.nan
    nan = roll._replace(trajectory=traj._replace(qpos=qpos)).measure(settings)
    assert not nan.success and nan.diverged
    assert nan.failure.mode == fm.UNSTABLE
    assert nan.failure.time_s == pytest.approx(traj.t_s[k])
    assert nan.failure.primitive == "placeHands"
    # A simulator blow-up (an absurd time step) is a failure too: here the first record of
    # the motion already has the torso 2.45 m low (through the floor, straight down: a fall
    # that is not backwards), before the state turns non-finite at 3 s.
    blow_up = PhysicsSettings(timestep_s=0.5, chunk_steps=10, record_every=1)
    o = _roll(place_hands, None, blow_up).measure(blow_up)
    assert not o.success and o.diverged
    assert o.failure.mode in (fm.UNSTABLE, fm.OTHER), o.failure
    assert o.failure.time_s <= (o.diverged_at_s or math.inf)


# ---------------------------------------------------------------- columns and report


def test_old_tables_read_the_modes_as_unknown_and_the_report_counts_them() -> None:
    old = read_results(OLD_GRIP_TABLE)  # written before the failure columns
    for grip in GRIP_SETTINGS:
        assert f"grip_{grip}_failure_mode" not in old.columns  # read as they are
        assert set(failure_column(old, f"grip_{grip}_failure_mode").tolist()) == {"unknown"}
        assert set(failure_column(old, f"grip_{grip}_failure_primitive").tolist()) == {""}
        assert np.isnan(failure_column(old, f"grip_{grip}_failure_s").to_numpy()).all()
        counts = failure_counts(old, f"grip_{grip}")
        rolled = column(old, f"grip_{grip}_reason").to_numpy() != NO_PLAN
        assert int(column(counts, "unknown").sum()) == int(rolled.sum())
    text = summary_markdown(old, images=False)
    assert "### First failure modes per grip setting" in text
    assert "| variant | grip | runs rolled out | completed | unknown |" in text
    # Modes written: counted per variant and grip; 'completed' only where it succeeded.
    new = old.copy()
    ok = column(new, "grip_real_success").to_numpy()
    planned = column(new, "n_planned").to_numpy() > 0
    new["grip_real_failure_mode"] = np.where(
        ok, "completed", np.where(planned, "hand_slipped", NO_PLAN)
    )
    counts = failure_counts(validate_results(new), "grip_real").set_index("variant")
    variants = column(new, "variant").to_numpy()
    for variant in np.unique(variants):
        mine = variants == variant
        assert counts.loc[variant, "n_rolled_out"] == int(planned[mine].sum())
        assert counts.loc[variant, "completed"] == int(ok[mine].sum())
        assert counts.loc[variant, "hand_slipped"] == int((planned & ~ok)[mine].sum())
    bad = new.copy()
    bad.loc[~ok, "grip_real_failure_mode"] = "completed"
    with pytest.raises(ConfigError, match="grip_real_failure_mode = 'completed'"):
        validate_results(bad)
    bad["grip_real_failure_mode"] = "fell_over"
    with pytest.raises(ConfigError, match="grip_real_failure_mode = 'fell_over'"):
        validate_results(bad)


def test_physics_table_gets_its_failure_columns(tmp_path: Path) -> None:
    old = read_results(OLD_GRIP_TABLE)
    plain = pd.DataFrame({c: old[c] for c in old.columns if not str(c).startswith("grip_")})
    ok = column(old, "grip_real_success").to_numpy()
    planned = column(old, "n_planned").to_numpy() > 0
    plain["physics_completed"] = old["grip_real_completed"]
    plain["physics_success"] = ok
    plain["physics_reason"] = old["grip_real_reason"]
    plain["physics_fell"] = False
    plain["physics_diverged"] = False
    plain["physics_peak_torque_fraction"] = 0.5
    unknown = validate_results(plain)  # a sweep --validate table of before: modes unknown
    assert list(unknown.columns) == list(plain.columns)  # nothing added to a table read
    assert int(column(failure_counts(unknown, "physics"), "unknown").sum()) == int(planned.sum())
    assert "### First failure modes in physics" in summary_markdown(unknown, images=False)
    tipped = planned & ~ok
    plain["physics_failure_mode"] = np.where(
        ok, "completed", np.where(planned, "tipped_back", NO_PLAN)
    )
    plain["physics_failure_primitive"] = np.where(tipped, "moveLHand", "")
    plain["physics_failure_s"] = np.where(tipped, 12.5, np.nan)
    path = tmp_path / "results.csv"
    plain.to_csv(path, index=False)
    back = read_results(path)
    np.testing.assert_array_equal(
        column(back, "physics_failure_s").to_numpy(), np.where(tipped, 12.5, np.nan)
    )
    assert column(back, "physics_failure_primitive").tolist() == list(
        np.where(tipped, "moveLHand", "")
    )
    counts = failure_counts(back, "physics")
    assert tipped.any() and int(column(counts, "tipped_back").sum()) == int(tipped.sum())
    assert int(column(counts, "n_rolled_out").sum()) == int(planned.sum())
    text = summary_markdown(back, images=False)
    section = text.split("### First failure modes in physics")[1].strip().splitlines()
    assert section[0] == "| variant | runs rolled out | completed | tipped_back |"
