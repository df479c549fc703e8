"""Design axes in a hardware config (ladderjax.config.hardware): ranges and lists expanded into
the product of variants, with generated names, strict errors and an opt-in for large products."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest

from ladderjax.config import HardwareConfig, load_hardware
from ladderjax.config.design_axes import (
    AXES_LIMIT,
    MAX_DESIGN_VARIANTS,
    DesignAxis,
    design_name,
    expand_axes,
)
from ladderjax.errors import ConfigError
from ladderjax.variants.hardware import HardwareVariant

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "configs" / "design_axes.yaml"


def _write(tmp_path: Path, text: str, name: str = "hw.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _load(tmp_path: Path, text: str) -> HardwareConfig:
    return load_hardware(_write(tmp_path, text))


def _message(tmp_path: Path, text: str) -> str:
    """Load ``text``, expect a ConfigError and return its message (one line, naming the file)."""
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_hardware(path)
    message = str(info.value)
    assert "\n" not in message, message
    assert message.startswith(str(path)), message
    return message


# --- the example config ------------------------------------------------------------------------


def test_example_config_loads() -> None:
    cfg = load_hardware(EXAMPLE)
    assert isinstance(cfg, HardwareConfig)
    assert len(cfg.variants) == 20
    pitches = [0, 5, 10, 15, 20]
    knees = ["+0", "-1", "-2", "-3"]
    assert cfg.names == tuple(f"legpitch+{p}_knees{k}cm" for p in pitches for k in knees)
    assert cfg.axes == (
        DesignAxis("leg_pitch_extra_deg", (0.0, 5.0, 10.0, 15.0, 20.0)),
        DesignAxis("shin_thickness_delta_m", (0.0, -0.01, -0.02, -0.03)),
    )
    assert cfg.name_prefix == ""
    last = cfg.variants[-1]
    assert last == HardwareVariant(
        "legpitch+20_knees-3cm",
        leg_pitch_extra_deg=20.0,
        shin_thickness_delta_m=-0.03,
        finger_torque_nm=0.8,
        thumb_torque_nm=1.6,
        friction=0.4,
    )
    # A file of listed variants records no axes.
    assert load_hardware(ROOT / "configs" / "hardware.yaml").axes == ()


# --- counts, names, order ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("axes", "count"),
    [
        ("  friction: [0.4]\n", 1),
        ("  leg_pitch_extra_deg: {start: 0, stop: 20, step: 5}\n", 5),
        ("  leg_pitch_extra_deg: {start: 3, stop: 3, step: 1}\n", 1),
        (
            "  leg_pitch_extra_deg: {start: 0, stop: 20, step: 5}\n"
            "  shin_thickness_delta_m: [0, -0.01, -0.02, -0.03]\n",
            20,
        ),
        (
            "  leg_pitch_extra_deg: [0, 10]\n"
            "  shin_thickness_delta_m: [0, -0.015]\n"
            "  finger_torque_nm: [0.8, 2, 4, 10]\n",
            16,
        ),
        ("  friction: {start: 0.2, stop: 1.0, step: 0.1}\n  torso_payload_kg: [0, 5, 10]\n", 27),
    ],
)
def test_product_counts(tmp_path: Path, axes: str, count: int) -> None:
    cfg = _load(tmp_path, "axes:\n" + axes)
    assert len(cfg.variants) == count
    assert len(set(cfg.names)) == count
    assert math.prod(len(a.values) for a in cfg.axes) == count


def test_generated_names_and_order(tmp_path: Path) -> None:
    cfg = _load(
        tmp_path,
        "axes:\n"
        "  finger_torque_nm: [10, 0.8]\n"  # listed order kept (not sorted)
        "  leg_pitch_extra_deg: {start: -5, stop: 5, step: 5}\n"
        "  shin_thickness_delta_m: [-0.015]\n",
    )
    assert cfg.names == (
        "fingers10Nm_legpitch-5_knees-1.5cm",
        "fingers10Nm_legpitch+0_knees-1.5cm",
        "fingers10Nm_legpitch+5_knees-1.5cm",
        "fingers0.8Nm_legpitch-5_knees-1.5cm",
        "fingers0.8Nm_legpitch+0_knees-1.5cm",
        "fingers0.8Nm_legpitch+5_knees-1.5cm",
    )
    # The first axis varies slowest; a range ascends.
    assert [(v.finger_torque_nm, v.leg_pitch_extra_deg) for v in cfg.variants] == [
        (10.0, -5.0),
        (10.0, 0.0),
        (10.0, 5.0),
        (0.8, -5.0),
        (0.8, 0.0),
        (0.8, 5.0),
    ]


def test_names_of_every_field_and_the_prefix(tmp_path: Path) -> None:
    cfg = _load(
        tmp_path,
        "name_prefix: map2\n"
        "axes:\n"
        "  thumb_torque_nm: [1.6]\n"
        "  friction: [0.4, 2]\n"
        "  joint_torque_scale: [1.5]\n"
        "  torso_payload_kg: [2.5]\n",
    )
    assert cfg.names == (
        "map2_thumb1.6Nm_friction0.4_jointtorque1.5x_payload2.5kg",
        "map2_thumb1.6Nm_friction2_jointtorque1.5x_payload2.5kg",
    )
    assert cfg.name_prefix == "map2"
    # The paper's names follow from the same rule.
    assert design_name({"leg_pitch_extra_deg": 10.0, "shin_thickness_delta_m": -0.015}) == (
        "legpitch+10_knees-1.5cm"
    )
    assert design_name({"finger_torque_nm": 4.0}) == "fingers4Nm"


def test_expanded_equals_hand_written(tmp_path: Path) -> None:
    defaults = "defaults:\n  friction: 0.5\n  thumb_torque_nm: null\n"
    expanded = _load(
        tmp_path,
        defaults + "axes:\n"
        "  leg_pitch_extra_deg: {start: 0, stop: 10, step: 10}\n"
        "  shin_thickness_delta_m: [0, -0.015]\n"
        "  finger_torque_nm: [4]\n",
    )
    listed = load_hardware(
        _write(
            tmp_path,
            defaults + "variants:\n"
            "  - {name: legpitch+0_knees+0cm_fingers4Nm, finger_torque_nm: 4}\n"
            "  - name: legpitch+0_knees-1.5cm_fingers4Nm\n"
            "    shin_thickness_delta_m: -0.015\n"
            "    finger_torque_nm: 4\n"
            "  - {name: legpitch+10_knees+0cm_fingers4Nm, leg_pitch_extra_deg: 10,"
            " finger_torque_nm: 4}\n"
            "  - name: legpitch+10_knees-1.5cm_fingers4Nm\n"
            "    leg_pitch_extra_deg: 10.0\n"
            "    shin_thickness_delta_m: -0.015\n"
            "    finger_torque_nm: 4.0\n",
            "listed.yaml",
        )
    )
    assert expanded.variants == listed.variants
    assert expanded.variants[0].thumb_torque_resolved_nm == 4.0  # the thumb follows the fingers
    # The library form gives the same variants.
    assert expand_axes(expanded.axes, {"friction": 0.5, "thumb_torque_nm": None}) == (
        listed.variants
    )


def test_range_values_are_rounded(tmp_path: Path) -> None:
    cfg = _load(
        tmp_path,
        "axes:\n"
        "  shin_thickness_delta_m: {start: -0.03, stop: 0, step: 0.01}\n"
        "  friction: {start: 0.2, stop: 0.5, step: 0.1}\n",
    )
    shins, frictions = (a.values for a in cfg.axes)
    assert shins == (-0.03, -0.02, -0.01, 0.0)  # exactly the literals, no float drift
    assert math.copysign(1.0, shins[-1]) == 1.0  # 0.0, not -0.0
    assert frictions == (0.2, 0.3, 0.4, 0.5)
    assert cfg.names[-4:] == (
        "knees+0cm_friction0.2",
        "knees+0cm_friction0.3",
        "knees+0cm_friction0.4",
        "knees+0cm_friction0.5",
    )
    # List values are rounded to 1e-9 too: -0.0 is 0, and a value off by 1e-12 is the same.
    cfg = _load(tmp_path, "axes:\n  shin_thickness_delta_m: [-0.0, -0.010000000000001]\n")
    assert cfg.axes[0].values == (0.0, -0.01)
    assert cfg.names == ("knees+0cm", "knees-1cm")


def test_listed_variants_come_first(tmp_path: Path) -> None:
    cfg = _load(
        tmp_path,
        "variants:\n  - name: stock\naxes:\n  finger_torque_nm: [2, 4]\n",
    )
    assert cfg.names == ("stock", "fingers2Nm", "fingers4Nm")
    assert cfg.variants[0] == HardwareVariant("stock")


# --- bad ranges and axes: one-line ConfigErrors naming the field, the value and what is allowed --

BAD = [
    # (id, yaml text, substrings the message must contain)
    ("top-key-typo", "axis:\n  friction: [1]\n", ["axis: unknown key", "did you mean 'axes'"]),
    (
        "range-key-typo",
        "axes:\n  friction: {start: 0, stpo: 1, step: 0.5}\n",
        ["axes.friction.stpo: unknown key", "did you mean 'stop'", "start, stop, step"],
    ),
    (
        "range-key-missing",
        "axes:\n  friction: {start: 0, stop: 1}\n",
        ["axes.friction: missing range key(s): step"],
    ),
    (
        "list-not-numeric",
        "axes:\n  friction: [0.4, high]\n",
        ["axes.friction[1] = 'high' is not allowed", "expected a number"],
    ),
    (
        "list-bool",
        "axes:\n  friction: [true]\n",
        ["axes.friction[0] = True is not allowed", "expected a number"],
    ),
    (
        "range-not-numeric",
        "axes:\n  friction: {start: 0, stop: one, step: 0.5}\n",
        ["axes.friction.stop = 'one' is not allowed", "expected a number"],
    ),
    (
        "axis-not-list-or-range",
        "axes:\n  friction: 0.4\n",
        [
            "axes.friction = 0.4 is not allowed",
            "a list of numbers or a mapping {start, stop, step}",
        ],
    ),
    (
        "step-zero",
        "axes:\n  leg_pitch_extra_deg: {start: 0, stop: 20, step: 0}\n",
        ["axes.leg_pitch_extra_deg.step = 0.0 is not allowed", "expected > 0"],
    ),
    (
        "step-negative",
        "axes:\n  leg_pitch_extra_deg: {start: 20, stop: 0, step: -5}\n",
        ["axes.leg_pitch_extra_deg.step = -5.0 is not allowed", "expected > 0"],
    ),
    (
        "stop-below-start",
        "axes:\n  shin_thickness_delta_m: {start: 0, stop: -0.03, step: 0.01}\n",
        ["axes.shin_thickness_delta_m.stop = -0.03 is not allowed", "expected >= start (0.0)"],
    ),
    (
        "stop-off-grid",
        "axes:\n  leg_pitch_extra_deg: {start: 0, stop: 12, step: 5}\n",
        ["axes.leg_pitch_extra_deg: stop = 12.0 is not allowed", "whole number of steps"],
    ),
    (
        "range-nan",
        "axes:\n  friction: {start: .nan, stop: 1, step: 0.5}\n",
        ["axes.friction.start = nan is not allowed", "expected a finite number"],
    ),
    (
        "list-inf",
        "axes:\n  friction: [.inf]\n",
        ["axes.friction[0] = inf is not allowed", "[0, 10]"],
    ),
    (
        "empty-list",
        "axes:\n  friction: []\n",
        ["axes.friction = [] is not allowed", "at least one"],
    ),
    (
        "repeated-value",
        "axes:\n  finger_torque_nm: [0.8, 2, 0.8]\n",
        ["axes.finger_torque_nm[2] = 0.8 is not allowed", "already given at [0]", "distinct"],
    ),
    (
        "repeated-after-rounding",
        "axes:\n  finger_torque_nm: [2, 2.0000000000001]\n",
        ["axes.finger_torque_nm[1] = 2.0000000000001 is not allowed", "already given at [0]"],
    ),
    (
        "list-value-out-of-range",
        "axes:\n  leg_pitch_extra_deg: [0, 40]\n",
        ["axes.leg_pitch_extra_deg[1] = 40 is not allowed", "[-30, 30]", "leg_pitch_extra_deg"],
    ),
    (
        "range-out-of-range",
        "axes:\n  leg_pitch_extra_deg: {start: 0, stop: 40, step: 10}\n",
        ["axes.leg_pitch_extra_deg.stop = 40.0 is not allowed", "a number in [-30, 30]"],
    ),
    (
        "not-a-field",
        "axes:\n  leg_pitch_deg: [0, 10]\n",
        ["axes.leg_pitch_deg: unknown key", "did you mean 'leg_pitch_extra_deg'", "friction"],
    ),
    (
        "not-numeric-field",
        "axes:\n  name: [a, b]\n",
        ["axes.name: not a numeric HardwareVariant field", "leg_pitch_extra_deg"],
    ),
    (
        "axis-also-in-defaults",
        "defaults:\n  friction: 0.5\naxes:\n  friction: [0.4, 2]\n",
        ["defaults.friction: not allowed with the design axis 'friction'"],
    ),
    ("axes-empty", "axes: {}\n", ["axes = {} is not allowed", "non-empty mapping"]),
    ("axes-a-list", "axes: [friction]\n", ["axes = ['friction'] is not allowed", "mapping"]),
    (
        "prefix-bad-characters",
        "name_prefix: my map\naxes:\n  friction: [1]\n",
        ["name_prefix = 'my map' is not allowed", "[A-Za-z0-9_.+-]"],
    ),
    (
        "max-variants-without-axes",
        "max_variants: 600\nvariants:\n  - name: stock\n",
        ["max_variants: allowed only with 'axes'"],
    ),
    (
        "max-variants-not-integer",
        "max_variants: 600.5\naxes:\n  friction: [1]\n",
        ["max_variants = 600.5 is not allowed", "expected an integer"],
    ),
    (
        "max-variants-zero",
        "max_variants: 0\naxes:\n  friction: [1]\n",
        ["max_variants = 0 is not allowed", f"an integer in [1, {MAX_DESIGN_VARIANTS}]"],
    ),
    (
        "name-collides-with-listed",
        "variants:\n  - {name: fingers4Nm, finger_torque_nm: 4}\n"
        "axes:\n  finger_torque_nm: [2, 4]\n",
        ["generated name 'fingers4Nm' is not allowed", "variants[0]", "name_prefix"],
    ),
    (
        "neither-variants-nor-axes",
        "defaults:\n  friction: 0.4\n",
        ["missing required key 'variants'", "'axes'"],
    ),
    (
        "payload-out-of-range",
        "axes:\n  friction: [0.4]\n  torso_payload_kg: [-1]\n",
        ["axes.torso_payload_kg[0] = -1 is not allowed", "[0, 50]"],
    ),
]


@pytest.mark.parametrize(("text", "expected"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_axes(tmp_path: Path, text: str, expected: list[str]) -> None:
    message = _message(tmp_path, text)
    for part in expected:
        assert part in message, message


def test_generated_name_too_long(tmp_path: Path) -> None:
    message = _message(
        tmp_path,
        "name_prefix: a_rather_long_prefix_for_names\n"
        "axes:\n"
        "  leg_pitch_extra_deg: [12.125]\n"
        "  shin_thickness_delta_m: [-0.0125]\n"
        "  finger_torque_nm: [0.875]\n",
    )
    assert "generated name 'a_rather_long_prefix_for_names_legpitch+12.125" in message
    assert "expected at most 64" in message


def test_design_axis_checks_itself() -> None:
    with pytest.raises(ConfigError, match="axis = 'name' is not allowed"):
        DesignAxis("name", (1.0,))
    with pytest.raises(ConfigError, match="distinct finite numbers"):
        DesignAxis("friction", (1.0, 1.0))
    with pytest.raises(ConfigError, match="axes = "):
        HardwareConfig(
            variants=(HardwareVariant("stock"),), axes=(DesignAxis("friction", (0.4, 1.0)),)
        )


# --- large products need an opt-in -------------------------------------------------------------

LARGE = (
    "axes:\n"
    "  leg_pitch_extra_deg: {start: 0, stop: 20, step: 1}\n"  # 21 values
    "  shin_thickness_delta_m: {start: -0.024, stop: 0, step: 0.001}\n"  # 25 values
)


def test_large_product_needs_opt_in(tmp_path: Path) -> None:
    assert AXES_LIMIT < 21 * 25
    message = _message(tmp_path, LARGE)
    assert f"axes: 21 x 25 = 525 variants is over {AXES_LIMIT}" in message
    assert "add 'max_variants: 525' to the file" in message

    cfg = _load(tmp_path, "max_variants: 525\n" + LARGE)
    assert len(cfg.variants) == 525
    assert cfg.names[:2] == ("legpitch+0_knees-2.4cm", "legpitch+0_knees-2.3cm")
    assert cfg.names[-1] == "legpitch+20_knees+0cm"
    assert len(set(cfg.names)) == 525

    message = _message(tmp_path, "max_variants: 524\n" + LARGE)
    assert "max_variants = 524 is not allowed; expected at least 525" in message


def test_listed_variants_count_towards_the_limit(tmp_path: Path) -> None:
    axes = "axes:\n  leg_pitch_extra_deg: {start: -25, stop: 24, step: 0.1}\n"  # 491 values
    listed = "variants:\n" + "".join(f"  - name: v{i}\n" for i in range(10))
    assert len(_load(tmp_path, axes).variants) == 491
    message = _message(tmp_path, listed + axes)
    assert "491 variants from the axes (+ 10 listed) is over 500" in message
    assert "'max_variants: 501'" in message
    assert len(_load(tmp_path, "max_variants: 501\n" + listed + axes).variants) == 501


def test_product_over_the_ceiling_is_refused(tmp_path: Path) -> None:
    text = (
        f"max_variants: {MAX_DESIGN_VARIANTS}\n"
        "axes:\n"
        "  leg_pitch_extra_deg: {start: -30, stop: 30, step: 0.5}\n"  # 121
        "  friction: {start: 0, stop: 10, step: 0.1}\n"  # 101
    )
    message = _message(tmp_path, text)
    assert "121 x 101 = 12221 variants is not allowed" in message
    assert f"at most {MAX_DESIGN_VARIANTS}" in message


# --- an ordinary config: sweep inputs, one batched model ---------------------------------------


def test_sweep_records_the_expanded_variants() -> None:
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.sweep.spec import load_sweep, sweep_inputs

    cfg = load_hardware(EXAMPLE)
    spec = load_sweep(EXAMPLE, ROOT / "sweeps" / "default.yaml", None, [0], PlannerSettings())
    assert spec.variants == cfg.variants
    recorded = sweep_inputs(spec)["variants"]
    assert recorded == [dataclasses.asdict(v) for v in cfg.variants]
    assert recorded[-1]["name"] == "legpitch+20_knees-3cm"
    assert recorded[-1]["shin_thickness_delta_m"] == -0.03


def test_resolved_config_records_the_axes(tmp_path: Path) -> None:
    from ladderjax.provenance import write_resolved

    cfg = load_hardware(EXAMPLE)
    path = write_resolved(tmp_path / "resolved_config.json", hardware=cfg)
    hardware = json.loads(path.read_text())["config"]["hardware"]
    assert hardware["axes"] == [
        {"field": "leg_pitch_extra_deg", "values": [0.0, 5.0, 10.0, 15.0, 20.0]},
        {"field": "shin_thickness_delta_m", "values": [0.0, -0.01, -0.02, -0.03]},
    ]
    assert [v["name"] for v in hardware["variants"]] == list(cfg.names)


def test_sweep_record_names_the_design_axes() -> None:
    """A sweep's resolved config records the axes its hardware file expands (beside the files
    and the execution), and none for a file that lists every variant."""
    from ladderjax.planner.settings import PlannerSettings
    from ladderjax.sweep import Execution, SweepFiles
    from ladderjax.sweep.launch import run_record
    from ladderjax.sweep.spec import load_sweep

    grid = ROOT / "sweeps" / "default.yaml"
    spec = load_sweep(EXAMPLE, grid, None, [0], PlannerSettings())
    record = run_record(SweepFiles(EXAMPLE, grid), Execution(), spec)
    assert record["design_axes"] == [
        {"field": "leg_pitch_extra_deg", "values": [0.0, 5.0, 10.0, 15.0, 20.0]},
        {"field": "shin_thickness_delta_m", "values": [0.0, -0.01, -0.02, -0.03]},
    ]
    assert record["variants_file"] == EXAMPLE and "execution" in record
    listed = ROOT / "configs" / "hardware.yaml"
    record = run_record(SweepFiles(listed, grid), Execution(), spec)
    assert "design_axes" not in record


@pytest.mark.slow
def test_design_variants_stack_into_one_model() -> None:
    from ladderjax.ladder.spec import LadderSpec
    from ladderjax.models.grid import compile_grid

    cfg = load_hardware(EXAMPLE)
    corners = [v for v in cfg.variants if v.name.startswith(("legpitch+0_", "legpitch+20_"))]
    corners = [v for v in corners if v.name.endswith(("+0cm", "-3cm"))]
    assert [v.name for v in corners] == [
        "legpitch+0_knees+0cm",
        "legpitch+0_knees-3cm",
        "legpitch+20_knees+0cm",
        "legpitch+20_knees-3cm",
    ]
    gm = compile_grid([LadderSpec(incline_deg=75.0)], corners)
    assert gm.stacked.size == 4
