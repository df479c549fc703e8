"""Tests of ladderjax.config: the shipped configs load, and bad YAML gives one-line ConfigErrors."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

import ladderjax.config as config
from ladderjax.config import (
    HardwareConfig,
    LadderGrid,
    axis_range,
    from_mapping,
    load_grid,
    load_hardware,
    load_yaml,
    variants_by_name,
)
from ladderjax.errors import ConfigError, LadderjaxError
from ladderjax.ladder.spec import LadderSpec
from ladderjax.variants.hardware import HardwareVariant

ROOT = Path(__file__).resolve().parents[1]

GOOD_GRID = """\
base:
  n_rungs: 8
  rung: {shape: circular, diameter_m: 0.04}
incline_deg: [75, 90]
rung_spacing_m: [0.25, 0.30]
"""


def _write(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _message(load: Callable[[Path], object], path: Path) -> str:
    """Load ``path``, expect a ConfigError and return its message (checked to be one line)."""
    with pytest.raises(ConfigError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message, message
    assert message.startswith(str(path)), message
    return message


# --- the shipped configs -----------------------------------------------------------------------


def test_public_names_are_exported() -> None:
    for name in (
        "HardwareConfig",
        "LadderGrid",
        "axis_range",
        "from_mapping",
        "load_grid",
        "load_hardware",
        "load_yaml",
        "variants_by_name",
    ):
        assert hasattr(config, name), name


def test_paper_grid_has_336_ladders_with_exact_values() -> None:
    grid = load_grid(ROOT / "sweeps" / "paper.yaml")
    assert grid.shape == (21, 16)
    assert grid.rung_spacing_m == tuple(k / 100 for k in range(20, 36))
    assert grid.incline_deg == tuple(float(d) for d in range(70, 91))
    assert (grid.rung_spacing_m[0], grid.rung_spacing_m[-1]) == (0.2, 0.35)
    assert (grid.incline_deg[0], grid.incline_deg[-1]) == (70.0, 90.0)
    ladders = grid.ladders()
    assert len(ladders) == 336
    assert len({(lad.incline_deg, lad.rung_spacing_m) for lad in ladders}) == 336
    # incline-major: all 16 spacings of 70 deg first
    assert [(lad.incline_deg, lad.rung_spacing_m) for lad in ladders[:2]] == [
        (70.0, 0.2),
        (70.0, 0.21),
    ]
    assert (ladders[16].incline_deg, ladders[16].rung_spacing_m) == (71.0, 0.2)
    assert (ladders[-1].incline_deg, ladders[-1].rung_spacing_m) == (90.0, 0.35)
    for lad in ladders:
        assert lad.n_rungs == 8
        assert lad.rung.shape == "circular" and lad.rung.diameter_m == 0.04
        assert lad.friction == LadderSpec().friction


def test_default_grid_has_2_ladders() -> None:
    grid = load_grid(ROOT / "sweeps" / "default.yaml")
    pairs = [(lad.incline_deg, lad.rung_spacing_m) for lad in grid.ladders()]
    assert pairs == [(74.0, 0.20), (74.0, 0.23)]
    assert all(isinstance(v, float) for v in grid.incline_deg)  # YAML ints became floats
    assert grid.base.rung.diameter_m == 0.04 and grid.base.n_rungs == 8


def test_hardware_yaml_has_the_six_variants() -> None:
    cfg = load_hardware(ROOT / "configs" / "hardware.yaml")
    stock = HardwareVariant(
        name="stock",
        leg_pitch_extra_deg=0.0,
        shin_thickness_delta_m=0.0,
        finger_torque_nm=0.8,
        thumb_torque_nm=1.6,
        friction=0.4,
    )
    expected = {
        "stock": stock,
        "legpitch+10": HardwareVariant("legpitch+10", leg_pitch_extra_deg=10.0),
        "knees-1.5cm": HardwareVariant("knees-1.5cm", shin_thickness_delta_m=-0.015),
        "legpitch+10_knees-1.5cm": HardwareVariant(
            "legpitch+10_knees-1.5cm", leg_pitch_extra_deg=10.0, shin_thickness_delta_m=-0.015
        ),
        "fingers4Nm": HardwareVariant("fingers4Nm", finger_torque_nm=4.0, thumb_torque_nm=4.0),
        "fingers10Nm": HardwareVariant("fingers10Nm", finger_torque_nm=10.0, thumb_torque_nm=10.0),
    }
    assert cfg.names == tuple(expected)
    for variant in cfg.variants:
        assert variant == expected[variant.name]
    assert (stock.finger_torque_nm, stock.thumb_torque_nm, stock.friction) == (0.8, 1.6, 0.4)


# --- good inputs: parsing rules ----------------------------------------------------------------


def test_defaults_merge_under_variants(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "defaults: {friction: 2.0, thumb_torque_nm: null}\n"
        "variants:\n  - name: a\n  - {name: b, friction: 0.5}\n",
        "hw.yaml",
    )
    cfg = load_hardware(path)
    assert [(v.name, v.friction, v.thumb_torque_nm) for v in cfg.variants] == [
        ("a", 2.0, None),
        ("b", 0.5, None),
    ]


def test_variants_by_name_keeps_order_and_lists_known_names() -> None:
    cfg = load_hardware(ROOT / "configs" / "hardware.yaml")
    picked = variants_by_name(cfg, ["knees-1.5cm", "stock"])
    assert [v.name for v in picked] == ["knees-1.5cm", "stock"]
    assert variants_by_name(cfg, None) == cfg.variants
    with pytest.raises(ConfigError) as info:
        variants_by_name(cfg, ["stock", "legpitch10"])
    message = str(info.value)
    assert "'legpitch10'" in message and "did you mean 'legpitch+10'" in message
    assert "fingers10Nm" in message and "\n" not in message


def test_axis_range_counts_in_integers() -> None:
    assert axis_range(0.20, 0.35, 0.01) == tuple(k / 100 for k in range(20, 36))
    assert axis_range(0.1, 0.3, 0.1) == (0.1, 0.2, 0.3)  # 0.1 + 2 * 0.1 != 0.3 in floats
    assert axis_range(5.0, 5.0, 1.0) == (5.0,)


@dataclass(frozen=True)
class _Inner:
    kind: Literal["a", "b"] = "a"
    count: int = 1


@dataclass(frozen=True)
class _Outer:
    scale: float
    label: str | None = None
    flag: bool = False
    inner: _Inner = field(default_factory=_Inner)
    sizes: tuple[float, ...] = ()


def test_from_mapping_converts_nested_values() -> None:
    data = {"scale": 2, "label": None, "flag": True, "inner": {"kind": "b"}, "sizes": [1, 2.5]}
    out = from_mapping(_Outer, data, "x.yaml")
    assert out == _Outer(scale=2.0, label=None, flag=True, inner=_Inner("b", 1), sizes=(1.0, 2.5))
    assert isinstance(out.scale, float) and isinstance(out.sizes[0], float)


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ({}, "x.yaml: missing required key(s): scale"),
        ({"scale": 1, "label": 3}, "x.yaml: label = 3 is not allowed; expected a string or null"),
        ({"scale": 1, "flag": "yes"}, "flag = 'yes' is not allowed; expected true or false"),
        ({"scale": 1, "inner": {"count": 2.0}}, "x.yaml: inner.count = 2.0 is not allowed"),
        (
            {"scale": 1, "sizes": [1, "2"]},
            "x.yaml: sizes[1] = '2' is not allowed; expected a number",
        ),
        ({"scale": 1, "inner": 3}, "inner = 3 is not allowed; expected a mapping (_Inner)"),
    ],
)
def test_from_mapping_rejects(data: dict[str, object], expected: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(_Outer, data, "x.yaml")
    assert expected in str(info.value)


# --- bad inputs: one-line ConfigErrors naming file, key and value ------------------------------

HW = "hardware"
GRID = "grid"
LOADERS: dict[str, Callable[[Path], object]] = {HW: load_hardware, GRID: load_grid}

BAD_INPUTS = [
    # (id, loader, yaml text, substrings the message must contain)
    ("yaml-syntax", HW, "variants:\n  - name: a\n  - name: [b\n", ["YAML syntax error", "line 4"]),
    (
        "yaml-duplicate-key",
        HW,
        "variants: []\nvariants: []\n",
        ["invalid YAML at line 2", "duplicate key 'variants'"],
    ),
    ("top-not-mapping", HW, "- name: stock\n", ["expected a mapping", "variants"]),
    ("empty-file", GRID, "", ["expected a mapping", "incline_deg"]),
    ("unknown-top-key", HW, "variant:\n  - name: a\n", ["variant: unknown key", "'variants'"]),
    (
        "unknown-variant-key",
        HW,
        "variants:\n  - name: a\n  - name: b\n    legpitch_extra_deg: 10\n",
        ["variants[1].legpitch_extra_deg: unknown key", "did you mean 'leg_pitch_extra_deg'"],
    ),
    (
        "string-for-float",
        HW,
        "variants:\n  - name: a\n    friction: high\n",
        ["variants[0].friction = 'high'", "expected a number"],
    ),
    (
        "bool-for-int",
        GRID,
        GOOD_GRID.replace("n_rungs: 8", "n_rungs: true"),
        ["base.n_rungs = True", "expected an integer"],
    ),
    (
        "float-for-int",
        GRID,
        GOOD_GRID.replace("n_rungs: 8", "n_rungs: 8.5"),
        ["base.n_rungs = 8.5", "expected an integer"],
    ),
    (
        "out-of-range-variant",
        HW,
        "variants:\n  - name: a\n    leg_pitch_extra_deg: 45\n",
        ["variants[0]: leg_pitch_extra_deg = 45.0", "[-30.0, 30.0]"],
    ),
    (
        "duplicate-name",
        HW,
        "variants:\n  - name: a\n  - name: b\n  - name: a\n",
        ["variants[2].name = 'a'", "variants[0]"],
    ),
    ("empty-variants", HW, "variants: []\n", ["variants = []", "non-empty list"]),
    ("missing-name", HW, "variants:\n  - friction: 0.5\n", ["variants[0]", "'name'"]),
    ("name-in-defaults", HW, "defaults: {name: x}\nvariants: [{name: a}]\n", ["defaults.name"]),
    (
        "incline-120",
        GRID,
        GOOD_GRID.replace("[75, 90]", "[75, 120]"),
        ["incline_deg=120.0", "rung_spacing_m=0.25", "incline_deg = 120.0", "<= 90.0"],
    ),
    (
        "spacing-0",
        GRID,
        GOOD_GRID.replace("[0.25, 0.30]", "[0, 0.30]"),
        ["rung_spacing_m=0.0", "rung_spacing_m = 0.0", "> 0.0"],
    ),
    (
        "negative-step",
        GRID,
        GOOD_GRID.replace("[75, 90]", "{start: 90, stop: 70, step: -1}"),
        ["incline_deg.step = -1.0 is not allowed", "expected > 0"],
    ),
    (
        "stop-below-start",
        GRID,
        GOOD_GRID.replace("[75, 90]", "{start: 90, stop: 70, step: 1}"),
        ["incline_deg.stop = 70.0 is not allowed", "expected >= start (90.0)"],
    ),
    (
        "stop-off-step",
        GRID,
        GOOD_GRID.replace("[0.25, 0.30]", "{start: 0.2, stop: 0.35, step: 0.1}"),
        ["rung_spacing_m: stop = 0.35", "whole number of steps"],
    ),
    ("empty-axis", GRID, GOOD_GRID.replace("[0.25, 0.30]", "[]"), ["rung_spacing_m = []"]),
    (
        "repeated-axis-value",
        GRID,
        GOOD_GRID.replace("[75, 90]", "[75, 90, 75]"),
        ["incline_deg[2] = 75 is not allowed", "already given at [0]", "distinct"],
    ),
    (
        "range-unknown-key",
        GRID,
        GOOD_GRID.replace("[75, 90]", "{start: 75, stop: 90, steps: 5}"),
        ["incline_deg.steps: unknown key", "did you mean 'step'"],
    ),
    (
        "unknown-base-rung-key",
        GRID,
        GOOD_GRID.replace("diameter_m: 0.04", "diamter_m: 0.04"),
        ["base.rung.diamter_m: unknown key", "did you mean 'diameter_m'"],
    ),
    (
        "unknown-base-stringer-key",
        GRID,
        GOOD_GRID.replace("  n_rungs: 8\n", "  n_rungs: 8\n  stringer: {width: 0.03}\n"),
        ["base.stringer.width: unknown key", "did you mean 'width_m'"],
    ),
    (
        "unknown-base-key",
        GRID,
        GOOD_GRID.replace("n_rungs: 8", "n_rung: 8"),
        ["base.n_rung: unknown key", "did you mean 'n_rungs'"],
    ),
    (
        "axis-in-base",
        GRID,
        GOOD_GRID.replace("n_rungs: 8", "incline_deg: 80"),
        ["base.incline_deg", "grid axis"],
    ),
    (
        "bad-rung-shape",
        GRID,
        GOOD_GRID.replace("shape: circular", "shape: hexagonal"),
        ["base.rung.shape = 'hexagonal'", "one of 'circular', 'rectangular'"],
    ),
    (
        "rung-spec-error",
        GRID,
        GOOD_GRID.replace("diameter_m: 0.04", "diameter_m: 0.5"),
        ["base.rung: rung.diameter_m = 0.5", "<= 0.2"],
    ),
    ("missing-axis", GRID, "incline_deg: [75]\n", ["missing required key 'rung_spacing_m'"]),
]


@pytest.mark.parametrize(
    ("loader", "text", "expected"),
    [case[1:] for case in BAD_INPUTS],
    ids=[case[0] for case in BAD_INPUTS],
)
def test_bad_input_gives_one_line_config_error(
    tmp_path: Path, loader: str, text: str, expected: list[str]
) -> None:
    message = _message(LOADERS[loader], _write(tmp_path, text))
    for part in expected:
        assert part in message, f"{part!r} not in {message!r}"


def test_bad_inputs_are_many_and_distinct() -> None:
    assert len({case[0] for case in BAD_INPUTS}) == len(BAD_INPUTS) >= 12
    assert len({case[2] for case in BAD_INPUTS}) == len(BAD_INPUTS)


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    for load in (load_yaml, load_hardware, load_grid):
        message = _message(load, path)
        assert message == f"{path}: no such file"


def test_directory_and_non_utf8_are_config_errors(tmp_path: Path) -> None:
    assert "cannot read" in _message(load_yaml, tmp_path)
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"description: caf\xe9\n")
    assert "not UTF-8" in _message(load_yaml, path)


def test_errors_share_the_hierarchy() -> None:
    assert issubclass(ConfigError, LadderjaxError)


def test_config_objects_validate_themselves() -> None:
    with pytest.raises(ConfigError, match="non-empty"):
        HardwareConfig(variants=())
    with pytest.raises(ConfigError, match="given twice"):
        HardwareConfig(variants=(HardwareVariant("a"), HardwareVariant("a")))
    with pytest.raises(ConfigError, match="distinct"):
        LadderGrid(base=LadderSpec(), incline_deg=(75.0, 75.0), rung_spacing_m=(0.25,))
    with pytest.raises(ConfigError, match="rung_spacing_m"):
        LadderGrid(base=LadderSpec(), incline_deg=(75.0,), rung_spacing_m=())
