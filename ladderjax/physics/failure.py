"""The first failure of a rollout, named like the paper's failure modes (method.md, "Physics
validation": lower legs against the ladder pushing the robot away; hands and feet landing off
target under the robot's weight; slipping feet; a fast arm swing tipping the robot backwards).

:func:`first_failure` is a pure function of a :class:`FailureTrace` (what the rollout measured,
record by record: :func:`ladderjax.physics.metrics.failure_trace`) and explicit thresholds. It
finds every *failure event*, the same criteria that fail a primitive or the plan in
:func:`ladderjax.physics.metrics.outcome` (so the mode is :data:`COMPLETED` exactly when the
outcome is a success), each at the record where it is first seen:

* :data:`UNSTABLE`: a record whose state or servo targets are not finite, or whose speed is over
  ``Thresholds.max_qvel`` (a simulator blow-up, a NaN; never a success);
* :data:`HAND_SLIPPED` / :data:`FOOT_SLIPPED`: a holding limb's contact point moved more than
  ``Thresholds.slip_m`` (0.03 m) from where it was at the primitive's start;
* :data:`LANDED_OFF_TARGET`: a moving limb ends its primitive (the fingers closed, the weight on
  it) more than ``Thresholds.reach_m`` (0.03 m) from its hold, at the primitive's end;
* :data:`TIPPED_BACK` (a fall): the torso ``Thresholds.fall_drop_m`` (0.25 m) below its plan or
  tilted ``Thresholds.fall_tilt_deg`` (45 deg) from it, leaning or moved away from the ladder
  (otherwise the fall is :data:`OTHER`);
* :data:`LOWER_LEG_ON_LADDER`: an unplanned lower-leg / ladder contact over
  ``Thresholds.unplanned_force_n`` (off by default: infinite);
* :data:`OTHER`: the rest (another unplanned contact over that limit, a fall that is not
  backwards, a plan not simulated to its end, a plan holding a non-finite value).

A failure often starts before these criteria see it: a shin presses on a rung and pushes the
robot off, and a foot lands off target only at the primitive's end. So, in the failing
primitive, from its start to the first failure event, two *onsets* count as well:

* :data:`LOWER_LEG_ON_LADDER`: a lower leg (a shin's collision bands, the knee cap at the top,
  and the ankle-pitch housing) hits a rung or stringer with a normal force of at least
  ``FailureThresholds.lower_leg_force_n``: a contact no plan has (the planner keeps the legs
  off the ladder), and in the failing primitive the failure that follows it (the swing foot
  off target, the standing foot sliding, the torso tipping) is the robot pushed off its plan.
  The detail gives the ladder's net force on the lower legs along the ladder plane's outward
  normal (positive: pushing the robot away). On the default sweep's 78 deg / 0.20 m plans the
  left knee cap rises into rung 2 from below while the left foot swings onto rung 0: the rung
  pushes the leg down (90-235 N) and, from the next record on, back away from the ladder
  (85-165 N), and the foot lands 4-9 cm off its hold;
* :data:`TIPPED_BACK`: the torso pitched more than ``FailureThresholds.tip_pitch_deg`` backwards
  (away from the ladder) from its plan, or moved more than ``FailureThresholds.tip_away_m`` away
  from the ladder.

The mode is the earliest of all (first in time); at one record the order of
:data:`PRECEDENCE` decides (a blow-up first, then causes before their consequences). These
onsets only name a failure the criteria above found: they never fail a rollout on their own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ladderjax.errors import SpecError
from ladderjax.physics.settings import Thresholds, check_number

COMPLETED = "completed"
LOWER_LEG_ON_LADDER = "lower_leg_on_ladder"
LANDED_OFF_TARGET = "landed_off_target"
FOOT_SLIPPED = "foot_slipped"
HAND_SLIPPED = "hand_slipped"
TIPPED_BACK = "tipped_back"
UNSTABLE = "unstable"
OTHER = "other"

# Every mode (report order), and what each means.
FAILURE_MODES: dict[str, str] = {
    COMPLETED: "every planned primitive completed, the whole plan simulated, no fall",
    LOWER_LEG_ON_LADDER: "a shin / knee pressed on a rung or stringer and pushed the robot away",
    LANDED_OFF_TARGET: "a moving hand or foot ended its primitive off its hold, under load",
    FOOT_SLIPPED: "a holding foot slipped",
    HAND_SLIPPED: "a holding hand slipped",
    TIPPED_BACK: "the torso pitched or moved away from the ladder, or the robot fell backwards",
    UNSTABLE: "the simulation blew up: a non-finite or too fast state, or non-finite targets",
    OTHER: "another failure (an unplanned contact, a fall not backwards, a cut-short rollout)",
}
# Order at one record: a blow-up makes every other measure meaningless; causes come before the
# failures they bring (a shin pushing, the torso tipping, then a limb slipping or missing).
PRECEDENCE: tuple[str, ...] = (
    UNSTABLE,
    LOWER_LEG_ON_LADDER,
    TIPPED_BACK,
    HAND_SLIPPED,
    FOOT_SLIPPED,
    LANDED_OFF_TARGET,
    OTHER,
)
_EPS_S = 1e-9


@dataclass(frozen=True)
class FailureThresholds:
    """The thresholds of the onsets (our choices; the failure criteria are ``Thresholds``').

    Attributes:
        lower_leg_force_n: A lower leg hits the ladder with at least this normal force: 20 N,
            about 5% of the stock robot's weight (42 kg, 412 N) and 20 times the
            ``Thresholds.contact_force_n`` that filters grazing touches (the force at which
            tests/test_physics.py calls a leg band's hit on a rung real).
        tip_pitch_deg: The torso pitched this far backwards from its plan: 10 deg, which moves
            the shoulders (about 0.5 m above the hips) about 9 cm, three hold tolerances.
        tip_away_m: The torso this far from its plan away from the ladder: 0.10 m, more than
            three hold tolerances (``Thresholds.reach_m``, 0.03 m) and twice the servo sag
            measured at the holds (3-5 cm, benchmarks/RESULTS.md "Servo sag").
    """

    lower_leg_force_n: float = 20.0
    tip_pitch_deg: float = 10.0
    tip_away_m: float = 0.10

    def __post_init__(self) -> None:
        check_number("failure.lower_leg_force_n", self.lower_leg_force_n, 0.0, 1e4)
        check_number("failure.tip_pitch_deg", self.tip_pitch_deg, 0.1, 90.0)
        check_number("failure.tip_away_m", self.tip_away_m, 1e-3, 2.0)


class WindowTrace(NamedTuple):
    """What one primitive's window measured.

    Attributes:
        name: Primitive name; ``cycle`` its climbing cycle.
        start_s: Window start; ``end_s`` its end (simulated time).
        slip_m: Per holding limb (``left_foot`` ...), (F,) the largest distance of its contact
            points from where they were at the window's first record (NaN outside the window).
        reach_error_m: Per moving limb, the largest distance of its contact points from their
            planned world points at the window's last record (NaN if not measured).
    """

    name: str
    cycle: int
    start_s: float
    end_s: float
    slip_m: dict[str, np.ndarray]
    reach_error_m: dict[str, float]


class FailureTrace(NamedTuple):
    """What a rollout measured, per record (F records), for :func:`first_failure`.

    Attributes:
        t_s: (F,) record times.
        finite: (F,) the state and servo targets are finite and no speed is over
            ``Thresholds.max_qvel``.
        torso_drop_m: (F,) torso height below its plan, m.
        torso_tilt_deg: (F,) angle of the torso's up axis from its planned direction, deg.
        pitch_back_deg: (F,) the torso's pitch from its plan about the rungs' axis, positive
            leaning away from the ladder, deg.
        away_m: (F,) the torso's displacement from its plan along the ladder plane's normal,
            positive away from the ladder (toward the side the robot climbs from), m.
        lower_leg_force_n: (F,) the largest normal force of a lower-leg geom on a ladder geom
            (rung or stringer), N (0 where none is over ``Thresholds.contact_force_n``).
        lower_leg_push_n: (F,) the net force of the ladder's contacts on the lower legs along
            the ladder plane's outward normal (positive: pushing the robot away), N.
        lower_leg_pair: (F,) the largest contact's ``"<robot geom> / <ladder geom>"`` ('' if
            none).
        other_unplanned_n: (F,) the largest normal force of any other unplanned contact, N.
        other_unplanned_pair: (F,) its pair ('' if none).
        windows: The primitives' windows, in time order.
        duration_s: The schedule's length (a rollout shorter than it was cut short).
        plan_fault: Why the plan itself is broken ('' if it is not): it never completes.
    """

    t_s: np.ndarray
    finite: np.ndarray
    torso_drop_m: np.ndarray
    torso_tilt_deg: np.ndarray
    pitch_back_deg: np.ndarray
    away_m: np.ndarray
    lower_leg_force_n: np.ndarray
    lower_leg_push_n: np.ndarray
    lower_leg_pair: tuple[str, ...]
    other_unplanned_n: np.ndarray
    other_unplanned_pair: tuple[str, ...]
    windows: tuple[WindowTrace, ...]
    duration_s: float
    plan_fault: str = ""


@dataclass(frozen=True)
class FailureMode:
    """The first failure of a rollout.

    Attributes:
        mode: One of :data:`FAILURE_MODES` (:data:`COMPLETED` on success).
        primitive: The primitive whose window it happened in ('' on success, or outside every
            window: the settling before the first, the records after the last);
            ``cycle`` its climbing cycle (-1 then).
        time_s: Simulated time of the record where it was first seen (NaN on success, and for
            a broken plan whose rollout saw nothing).
        detail: What was measured, with the threshold ('' on success).
    """

    mode: str
    primitive: str = ""
    cycle: int = -1
    time_s: float = math.nan
    detail: str = ""

    def __post_init__(self) -> None:
        if self.mode not in FAILURE_MODES:
            raise SpecError(f"failure mode = {self.mode!r}; expected one of {list(FAILURE_MODES)}")

    @property
    def label(self) -> str:
        """``mode`` with where and when (``"foot_slipped in placeLFoot[0] at 7.52 s"``)."""
        if self.mode == COMPLETED:
            return COMPLETED
        where = f" in {self.primitive}[{self.cycle}]" if self.primitive else ""
        when = f" at {self.time_s:.3f} s" if math.isfinite(self.time_s) else ""
        return f"{self.mode}{where}{when}"


class _Event(NamedTuple):
    time_s: float
    rank: int
    mode: str
    window: int | None
    detail: str


def _over(values: np.ndarray, limit: float) -> np.ndarray:
    """``values > limit`` with NaN counting as over (as ``metrics.exceeds``)."""
    with np.errstate(invalid="ignore"):
        return ~(np.asarray(values, dtype=float) <= limit)


def _first(mask: np.ndarray) -> int | None:
    idx = np.flatnonzero(mask)
    return int(idx[0]) if idx.size else None


def _window_of(windows: tuple[WindowTrace, ...], t: float) -> int | None:
    for w, win in enumerate(windows):
        if win.start_s - _EPS_S <= t <= win.end_s + _EPS_S:
            return w
    return None


def _event(trace: FailureTrace, t: float, mode: str, detail: str, window: int | None = None):
    w = _window_of(trace.windows, t) if window is None else window
    return _Event(t, PRECEDENCE.index(mode), mode, w, detail)


def _failure_events(trace: FailureTrace, th: Thresholds) -> list[_Event]:
    """Every failure criterion of metrics.outcome, at the record where it is first seen."""
    t = np.asarray(trace.t_s, dtype=float)
    finite = np.asarray(trace.finite, dtype=bool)
    events: list[_Event] = []
    i = _first(~finite)
    if i is not None:
        detail = f"non-finite state or targets, or a speed over {th.max_qvel:g}"
        events.append(_event(trace, float(t[i]), UNSTABLE, detail))
    fall = finite & (
        _over(trace.torso_drop_m, th.fall_drop_m) | _over(trace.torso_tilt_deg, th.fall_tilt_deg)
    )
    i = _first(fall)
    if i is not None:
        back = trace.pitch_back_deg[i] > 0.0 or trace.away_m[i] > 0.0
        detail = (
            f"fell (torso {trace.torso_drop_m[i]:.3f} m low, tilted "
            f"{trace.torso_tilt_deg[i]:.1f} deg; > {th.fall_drop_m} m or {th.fall_tilt_deg} deg)"
        )
        events.append(_event(trace, float(t[i]), TIPPED_BACK if back else OTHER, detail))
    for w, win in enumerate(trace.windows):
        sel = (t >= win.start_s - _EPS_S) & (t <= win.end_s + _EPS_S)
        for limb, series in win.slip_m.items():
            s = np.asarray(series, dtype=float)
            i = _first(sel & finite & _over(s, th.slip_m))
            if i is not None:
                peak = float(np.nanmax(np.where(sel & finite, s, np.nan)))
                mode = HAND_SLIPPED if limb.endswith("hand") else FOOT_SLIPPED
                detail = f"{limb} slipped {peak:.3f} m (> {th.slip_m} m)"
                events.append(_event(trace, float(t[i]), mode, detail, w))
        if win.end_s > t[-1] + _EPS_S:
            events.append(_event(trace, float(t[-1]), OTHER, "not simulated to its end", w))
        elif sel.any() and finite[np.flatnonzero(sel)[-1]]:
            f_end = int(np.flatnonzero(sel)[-1])
            for limb, e in win.reach_error_m.items():
                if _over(np.array(e), th.reach_m):
                    detail = f"{limb} missed its hold by {e:.3f} m (> {th.reach_m} m)"
                    events.append(_event(trace, float(t[f_end]), LANDED_OFF_TARGET, detail, w))
        for force, pairs, mode in (
            (trace.lower_leg_force_n, trace.lower_leg_pair, LOWER_LEG_ON_LADDER),
            (trace.other_unplanned_n, trace.other_unplanned_pair, OTHER),
        ):
            f = np.asarray(force, dtype=float)
            i = _first(sel & finite & (f > th.unplanned_force_n))
            if i is not None:
                detail = f"unplanned contact {pairs[i]} ({f[i]:.0f} N > {th.unplanned_force_n} N)"
                events.append(_event(trace, float(t[i]), mode, detail, w))
    if trace.duration_s > t[-1] + _EPS_S:
        detail = f"simulated {t[-1]:.3f} s of the plan's {trace.duration_s:.3f} s"
        events.append(_event(trace, float(t[-1]), OTHER, detail))
    if trace.plan_fault:
        # A fact of the input, not of a moment: whatever the rollout saw comes first.
        events.append(_Event(math.inf, PRECEDENCE.index(OTHER), OTHER, None, trace.plan_fault))
    return events


def _onsets(trace: FailureTrace, limits: FailureThresholds, failure: _Event) -> list[_Event]:
    """The lower-leg and tipping onsets in the failing window, up to the failure."""
    t = np.asarray(trace.t_s, dtype=float)
    if failure.window is not None:
        lo = trace.windows[failure.window].start_s
    else:  # outside every window: after the last one, or the settling before the first
        ends = [win.end_s for win in trace.windows if win.end_s <= failure.time_s]
        lo = max(ends) if ends else 0.0
    span = (
        np.asarray(trace.finite, dtype=bool) & (t >= lo - _EPS_S) & (t <= failure.time_s + _EPS_S)
    )
    away = np.asarray(trace.away_m, dtype=float)
    pitch = np.asarray(trace.pitch_back_deg, dtype=float)
    out = []
    force = np.asarray(trace.lower_leg_force_n, dtype=float)
    i = _first(span & (force >= limits.lower_leg_force_n))
    if i is not None:
        detail = (
            f"{trace.lower_leg_pair[i]} hit with {force[i]:.0f} N (>= "
            f"{limits.lower_leg_force_n:g} N; {trace.lower_leg_push_n[i]:+.0f} N along the "
            "ladder's outward normal)"
        )
        out.append(_event(trace, float(t[i]), LOWER_LEG_ON_LADDER, detail, failure.window))
    i = _first(span & ((pitch > limits.tip_pitch_deg) | (away > limits.tip_away_m)))
    if i is not None:
        detail = (
            f"torso pitched {pitch[i]:.1f} deg back, {away[i]:.3f} m away from the ladder "
            f"(> {limits.tip_pitch_deg:g} deg or {limits.tip_away_m:g} m)"
        )
        out.append(_event(trace, float(t[i]), TIPPED_BACK, detail, failure.window))
    return out


def first_failure(
    trace: FailureTrace, thresholds: Thresholds, limits: FailureThresholds | None = None
) -> FailureMode:
    """The first failure of a rollout (module docstring), or :data:`COMPLETED`.

    Args:
        trace: What the rollout measured.
        thresholds: The outcome's thresholds (the failure criteria).
        limits: The onsets' thresholds (default: ``FailureThresholds()``).

    Returns:
        The mode, the primitive and time where it was first seen, and what was measured.
    """
    limits = limits or FailureThresholds()
    events = _failure_events(trace, thresholds)
    if not events:
        return FailureMode(COMPLETED)
    failure = min(events, key=lambda e: (e.time_s, e.rank))
    if math.isfinite(failure.time_s):
        events += _onsets(trace, limits, failure)
    first = min(events, key=lambda e: (e.time_s, e.rank))
    win = trace.windows[first.window] if first.window is not None else None
    return FailureMode(
        mode=first.mode,
        primitive=win.name if win is not None else "",
        cycle=win.cycle if win is not None else -1,
        time_s=first.time_s if math.isfinite(first.time_s) else math.nan,
        detail=first.detail,
    )
