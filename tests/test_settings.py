"""Planner settings are validated once, where they are defined (``ladderjax.planner.settings``).

What is tested here: the defaults and the suite's own settings are accepted; every bad value
(below its least value, out of range, NaN, inf where a finite one is needed, a bool for a
number, a number for a bool) is one ``SettingError`` naming the field and its value, also
through ``dataclasses.replace``; the sweep's spec refuses anything but ``PlannerSettings``; the
``plan`` and ``sweep`` commands name their own flag for a bad setting, and their
``--waypoint-clearance`` and ``--repair-clearance`` flags set their setting alone.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest
from sweep_inputs import TINY_SETTINGS

from ladderjax.arguments import build_parser
from ladderjax.cli import main, planner_settings
from ladderjax.errors import ConfigError
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner.settings import PlannerSettings, SettingError
from ladderjax.sweep.spec import SweepSpec
from ladderjax.variants.hardware import HardwareVariant


def test_defaults_and_the_suites_settings_are_accepted() -> None:
    default = PlannerSettings()
    assert default.n_samples == 50 and default.time_limit_s is None
    cases: tuple[dict[str, Any], ...] = (
        {"n_samples": 4, "rungs": 0, "max_attempts": 1, "time_limit_s": 900.0},
        {"time_limit_s": 0.15},
        {"repair_samples": 0, "max_depth": 0, "joint_radius_rad": 0.0, "foot_hold_range": 1.0},
    )
    for fields in cases:
        PlannerSettings(**fields)  # no error
    assert TINY_SETTINGS.n_samples == 4


BAD = [
    ("n_samples", 0),
    ("n_samples", 2.5),
    ("n_samples", True),
    ("rungs", -1),
    ("seed", -5),
    ("max_attempts", 0),
    ("dest_iters", 0),
    ("project_iters", 0),
    ("max_depth", -1),
    ("repair_samples", -1),
    ("joint_radius_rad", -0.1),
    ("joint_radius_rad", math.nan),
    ("root_radius_m", "0.03"),
    ("foot_hold_range", 1.5),
    ("com_shift_frac", -0.1),
    ("eps_rad", 0.0),
    ("speed_rad_s", math.inf),
    ("com_shift_weight", 0.0),
    ("waypoint_posture", math.nan),
    ("guide_paths", 1),
    ("weight_shift", "yes"),
    ("time_limit_s", 0.0),
    ("time_limit_s", -5.0),
    ("time_limit_s", math.nan),
    ("time_limit_s", math.inf),
    ("time_limit_s", True),
]


@pytest.mark.parametrize(("field", "value"), BAD, ids=[f"{f}={v!r}" for f, v in BAD])
def test_bad_setting_is_one_error_naming_the_field(field: str, value: object) -> None:
    fields: dict[str, Any] = {field: value}
    with pytest.raises(SettingError) as info:
        PlannerSettings(**fields)
    err = info.value
    assert isinstance(err, ConfigError)
    assert err.field == field and err.value is value
    message = str(err)
    assert "\n" not in message and message.startswith(f"{field} = {value!r} is not allowed")
    # A copy with the bad value is validated too.
    with pytest.raises(SettingError):
        dataclasses.replace(PlannerSettings(), **fields)


def test_sweep_spec_takes_planner_settings_only() -> None:
    ladders = (LadderSpec(incline_deg=80.0, rung_spacing_m=0.25),)
    variants = (HardwareVariant(),)
    SweepSpec(ladders, variants, (0,), PlannerSettings(rungs=0))  # no error
    with pytest.raises(ConfigError, match="settings"):
        SweepSpec(ladders, variants, (0,), {"n_samples": 4})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["plan", "--samples", "0"], "--samples"),
        (["plan", "--time-limit", "nan"], "--time-limit"),
        (["plan", "--seed", "-1"], "--seed"),
        (["sweep", "--max-attempts", "0"], "--max-attempts"),
        (["sweep", "--rungs", "-2"], "--rungs"),
    ],
)
def test_commands_name_their_flag(
    argv: list[str], flag: str, capsys: pytest.CaptureFixture[str], tmp_path
) -> None:
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{flag} = " in err[0], err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["plan", "sweep"])
@pytest.mark.parametrize("field", ["waypoint_clearance", "repair_clearance"])
def test_clearance_flags_set_their_planner_setting(command: str, field: str) -> None:
    parser = build_parser()
    flag = "--" + field.replace("_", "-")
    default = planner_settings(parser.parse_args([command]))
    on = planner_settings(parser.parse_args([command, flag]))
    off = planner_settings(parser.parse_args([command, "--no-" + flag[2:]]))
    assert getattr(default, field) is getattr(PlannerSettings(), field)
    assert (getattr(on, field), getattr(off, field)) == (True, False)
    # Only that setting differs.
    assert dataclasses.replace(on, **{field: getattr(off, field)}) == off
