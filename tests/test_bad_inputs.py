"""Bad inputs across the command line (issue 19): a table of cases, one per class of mistake.

Every case runs a ``ladderjax`` command in-process (``ladderjax.cli.main``) on a file or flag
built by hand here (no planning run), and must exit with status 2, print exactly one line on
stderr and no traceback, end within 10 s, and leave nothing behind in its folder that a
later run could take for results (the folder's listing is the same before and after). A few
cases also run end to end as ``python -m ladderjax`` in a subprocess.

The classes: plan files read by ``validate`` (JSON and npz: truncated, empty, binary, wrong
schema, wrong shapes and dtypes, NaN, reversed times, out-of-range indices); the flags of
``plan``, ``sweep``, ``validate`` and ``report``; YAML limits and garbage (deep nesting, alias
bombs, huge grids, FIFOs, NaN/inf, unknown keys, empty and missing files); results tables read
by ``report`` (ranges, schema, --baseline, --out). Apart from the table: a plan with a NaN in
any array never validates as completed, and a results folder with a torn resolved config is
not stuck.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import shutil
import subprocess
import sys
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ladderjax.cli import main
from ladderjax.errors import ConfigError, SpecError
from ladderjax.physics import PhysicsSettings, rollout_plans, validate_plan
from ladderjax.planner.plan import Plan
from ladderjax.planner.plan_file import load_plan
from ladderjax.report.results_file import write_results
from ladderjax.report.table import BLOCKING_CONSTRAINTS
from ladderjax.sweep.store import RESOLVED_JSON, prepare_dir

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
HARDWARE = ROOT / "configs" / "hardware.yaml"
GRID = ROOT / "sweeps" / "default.yaml"
# An in-process case is refused before any real work (well under a second), while an unbounded
# one (a YAML alias bomb, a FIFO, a 10^9-ladder grid) would run on for minutes: 10 s is the
# issue's bound with a wide margin. A subprocess case also pays the interpreter's imports (JAX,
# MuJoCo: seconds, more on a loaded 2-core machine), so its bound is a hang guard only.
LIMIT_S = 10.0
SUBPROCESS_LIMIT_S = 120.0

# A case builds its inputs in a folder and returns the command line to run there.
Case = Callable[[Path], list[str]]


# --- inputs built by hand ----------------------------------------------------------------------


def _plan_dir(folder: Path) -> Path:
    """A copy of the stored valid plan as ``folder/plan/plan.{json,npz}``; returns the folder."""
    plan = folder / "plan"
    plan.mkdir()
    for suffix in (".json", ".npz"):
        shutil.copy(DATA / f"plan_place_hands{suffix}", plan / f"plan{suffix}")
    return plan


def _edit_json(edit: Callable[[dict], object]) -> Case:
    """A plan whose JSON summary ``edit`` changed in place (its result is ignored)."""

    def case(folder: Path) -> list[str]:
        plan = _plan_dir(folder)
        doc = json.loads((plan / "plan.json").read_text())
        edit(doc)
        (plan / "plan.json").write_text(json.dumps(doc))
        return ["validate", str(plan)]

    return case


def _json_text(text: bytes) -> Case:
    """A plan whose JSON file holds ``text``."""

    def case(folder: Path) -> list[str]:
        plan = _plan_dir(folder)
        (plan / "plan.json").write_bytes(text)
        return ["validate", str(plan)]

    return case


def _edit_npz(edit: Callable[[dict[str, np.ndarray]], None]) -> Case:
    """A plan whose arrays ``edit`` changed in place (and saved again)."""

    def case(folder: Path) -> list[str]:
        plan = _plan_dir(folder)
        with np.load(plan / "plan.npz") as data:
            arrays = {k: np.array(data[k]) for k in data.files}
        edit(arrays)
        np.savez(plan / "plan.npz", **arrays)  # pyright: ignore[reportArgumentType]
        return ["validate", str(plan)]

    return case


def _npz_bytes(make: Callable[[bytes], bytes | None]) -> Case:
    """A plan whose npz file holds ``make(original bytes)`` (``None``: no npz file)."""

    def case(folder: Path) -> list[str]:
        plan = _plan_dir(folder)
        new = make((plan / "plan.npz").read_bytes())
        if new is None:
            (plan / "plan.npz").unlink()
        else:
            (plan / "plan.npz").write_bytes(new)
        return ["validate", str(plan)]

    return case


def _set(name: str, value: Callable[[np.ndarray], np.ndarray]) -> Callable[[dict], None]:
    def edit(arrays: dict[str, np.ndarray]) -> None:
        arrays[name] = value(arrays[name])

    return edit


def _drop(arrays: dict[str, np.ndarray], name: str) -> None:
    del arrays[name]


def _nan_at(a: np.ndarray) -> np.ndarray:
    a = a.astype(np.float64)
    a.flat[a.size // 2] = np.nan
    return a


def _object_array(a: np.ndarray) -> np.ndarray:
    return np.array([object()] * len(a), dtype=object)


PLAN_FILE_CASES: dict[str, Case] = {
    "json truncated": lambda f: _json_text((DATA / "plan_place_hands.json").read_bytes()[:200])(f),
    "json empty": _json_text(b""),
    "json {}": _json_text(b"{}"),
    "json []": _json_text(b"[]"),
    "json null": _json_text(b"null"),
    "json binary": _json_text(bytes(range(256)) * 4),
    "json 100000-deep list": _json_text(b"[" * 100_000 + b"]" * 100_000),
    "json without ladder": _edit_json(lambda d: d.pop("ladder")),
    "json ladder incline 300": _edit_json(lambda d: d["ladder"].update(incline_deg=300)),
    "json ladder a string": _edit_json(lambda d: d.update(ladder="tall")),
    "json variant unknown key": _edit_json(lambda d: d["variant"].update(wings=2)),
    "json seed -1": _edit_json(lambda d: d.update(seed=-1)),
    "json seed a string": _edit_json(lambda d: d.update(seed="0")),
    "json primitives not a list": _edit_json(lambda d: d.update(primitives={})),
    "json primitive state unknown": _edit_json(lambda d: d["primitives"][0].update(state="done")),
    "json primitive cycle bool": _edit_json(lambda d: d["primitives"][0].update(cycle=True)),
    "json stance_names one short": _edit_json(lambda d: d["stance_names"].pop()),
    "json timings NaN": _edit_json(lambda d: d["timings"].update(wall_s=float("nan"))),
    "json attempts missing": _edit_json(lambda d: d.pop("attempts")),
    "json stance_refs ragged": _edit_json(lambda d: d["stance_refs"]["body"][0].pop()),
    "npz missing": _npz_bytes(lambda b: None),
    "npz empty": _npz_bytes(lambda b: b""),
    "npz random bytes": _npz_bytes(lambda b: np.random.default_rng(0).bytes(len(b))),
    "npz truncated": _npz_bytes(lambda b: b[: len(b) // 2]),
    "npz a zip without arrays": _npz_bytes(lambda b: _empty_zip()),
    "npz a single .npy": _npz_bytes(lambda b: _npy_bytes()),
    "npz without torques_nm": _edit_npz(lambda a: _drop(a, "torques_nm")),
    "npz qpos 1-D": _edit_npz(_set("qpos", lambda q: q[:, 0])),
    "npz qpos no rows": _edit_npz(_set("qpos", lambda q: q[:0])),
    "npz qpos one row short of t_s": _edit_npz(_set("qpos", lambda q: q[:-1])),
    "npz qpos wrong nq": _edit_npz(_set("qpos", lambda q: q[:, :-1])),
    "npz qpos strings": _edit_npz(_set("qpos", lambda q: q.astype(str))),
    "npz qpos object (pickled)": _edit_npz(_set("qpos", _object_array)),
    "npz qpos inf": _edit_npz(_set("qpos", lambda q: np.where(q == q.max(), np.inf, q))),
    "npz t_s NaN": _edit_npz(_set("t_s", _nan_at)),
    "npz t_s reversed": _edit_npz(_set("t_s", lambda t: t[::-1].copy())),
    "npz t_s repeated time": _edit_npz(_set("t_s", lambda t: np.r_[t[:5], t[4:-1]])),
    "npz forces_n wrong shape": _edit_npz(_set("forces_n", lambda f: f[:, :8])),
    "npz stance_point_world_m NaN": _edit_npz(_set("stance_point_world_m", _nan_at)),
    "npz stance_id out of range": _edit_npz(_set("stance_id", lambda s: s + 100)),
    "npz stance_body_id negative": _edit_npz(_set("stance_body_id", lambda b: b - 1000)),
    "npz stance_active floats": _edit_npz(_set("stance_active", lambda a: a.astype(float))),
    "npz primitive_id out of order": _edit_npz(_set("primitive_id", lambda p: p[::-1].copy())),
}


def _empty_zip() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("readme.txt", "no arrays here")
    return buf.getvalue()


def _npy_bytes() -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.zeros(3))
    return buf.getvalue()


def _flags(*argv: str) -> Case:
    """A command line that needs no files but a fresh ``--out`` inside the case's folder."""

    def case(folder: Path) -> list[str]:
        return [a.replace("{out}", str(folder / "out")) for a in argv]

    return case


def _with_fifo(make: Callable[[Path], list[str]]) -> Case:
    def case(folder: Path) -> list[str]:
        fifo = folder / "fifo.yaml"
        os.mkfifo(fifo)
        return make(fifo)

    return case


def _out_is_file(command: str) -> Case:
    def case(folder: Path) -> list[str]:
        (folder / "taken").write_text("a file\n")
        if command == "report":
            return ["report", str(_results_dir(folder, {})), "--out", str(folder / "taken")]
        return ["plan", "--variants", str(HARDWARE), "--out", str(folder / "taken")]

    return case


PLAN = ("plan", "--variants", str(HARDWARE), "--out", "{out}")
SWEEP = ("sweep", "--variants", str(HARDWARE), "--ladders", str(GRID), "--out", "{out}")
VALIDATE = ("validate", str(DATA / "plan_place_hands.json"))

FLAG_CASES: dict[str, Case] = {
    "plan --samples 0": _flags(*PLAN, "--samples", "0"),
    "plan --batch 0": _flags(*PLAN, "--batch", "0"),
    "plan --max-attempts 0": _flags(*PLAN, "--max-attempts", "0"),
    "plan --rungs -1": _flags(*PLAN, "--rungs", "-1"),
    "plan --seed -1": _flags(*PLAN, "--seed", "-1"),
    "plan --rrd-stride 0": _flags(*PLAN, "--rrd-stride", "0"),
    "plan --time-limit nan": _flags(*PLAN, "--time-limit", "nan"),
    "plan --time-limit -5": _flags(*PLAN, "--time-limit", "-5"),
    "plan --time-limit 0": _flags(*PLAN, "--time-limit", "0"),
    "plan --time-limit inf": _flags(*PLAN, "--time-limit", "inf"),
    "plan --incline 300": _flags(*PLAN, "--incline", "300"),
    "plan --spacing nan": _flags(*PLAN, "--spacing", "nan"),
    "plan --variant nosuch": _flags(*PLAN, "--variant", "nosuch"),
    "plan --samples abc": _flags(*PLAN, "--samples", "abc"),
    "plan --out a file": _out_is_file("plan"),
    "plan --variants FIFO": _with_fifo(lambda p: ["plan", "--variants", str(p), "--out", "x"]),
    "sweep --time-limit nan": _flags(*SWEEP, "--time-limit", "nan"),
    "sweep --time-limit -5": _flags(*SWEEP, "--time-limit", "-5"),
    "sweep --time-limit 0": _flags(*SWEEP, "--time-limit", "0"),
    "sweep --time-limit inf": _flags(*SWEEP, "--time-limit", "inf"),
    "sweep --samples 0": _flags(*SWEEP, "--samples", "0"),
    "sweep --batch 0": _flags(*SWEEP, "--batch", "0"),
    "sweep --seeds 0": _flags(*SWEEP, "--seeds", "0"),
    "sweep --workers 0": _flags(*SWEEP, "--workers", "0"),
    "sweep --workers abc": _flags(*SWEEP, "--workers", "abc"),
    "sweep --workers 2 --backend ray": _flags(*SWEEP, "--workers", "2", "--backend", "ray"),
    "validate --threads 0": _flags(*VALIDATE, "--threads", "0"),
    "validate --threads -1": _flags(*VALIDATE, "--threads", "-1"),
    "validate --rrd-stride 0": _flags(*VALIDATE, "--rrd-stride", "0"),
    "validate --friction nan": _flags(*VALIDATE, "--friction", "nan"),
    "validate --friction -1": _flags(*VALIDATE, "--friction", "-1"),
    "validate --servo-saturation 0": _flags(*VALIDATE, "--servo-saturation", "0"),
    "validate --servo-saturation nan": _flags(*VALIDATE, "--servo-saturation", "nan"),
    "validate no such plan": _flags("validate", "{out}/plan.json"),
}


def _yaml(text: str | bytes, kind: str = "variants") -> Case:
    """``summary`` with a variants (or ladders) file holding ``text``; the other one valid."""

    def case(folder: Path) -> list[str]:
        path = folder / f"{kind}.yaml"
        path.write_bytes(text.encode() if isinstance(text, str) else text)
        other = {"variants": ["--ladders", str(GRID)], "ladders": ["--variants", str(HARDWARE)]}
        return ["summary", f"--{kind}", str(path), *other[kind]]

    return case


_BOMB = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]\n" for a, b in zip("abcdefgh", "bcdefghi", strict=True)
)
YAML_CASES: dict[str, Case] = {
    "variants 20000-deep list": _yaml("variants: " + "[" * 20_000 + "]" * 20_000 + "\n"),
    "variants 5000-deep map": _yaml("description: " + "{a: " * 5000 + "1" + "}" * 5000 + "\n"),
    "variants alias bomb under description": _yaml(_BOMB + "description: *i\nvariants: []\n"),
    "variants alias to itself": _yaml("description: &a [*a]\nvariants: [{name: s}]\n"),
    "variants unknown key": _yaml("variants:\n  - name: stock\n    wings: 2\n"),
    "variants friction .nan": _yaml("variants:\n  - name: stock\n    friction: .nan\n"),
    "variants friction .inf": _yaml("variants:\n  - name: stock\n    friction: .inf\n"),
    "variants friction a string": _yaml("variants:\n  - name: stock\n    friction: high\n"),
    "variants 1001 of them": _yaml(
        "variants:\n" + "".join(f"  - name: v{i}\n" for i in range(1001))
    ),
    "variants garbage": _yaml("variants: [name: {\n"),
    "variants binary": _yaml(bytes(range(256))),
    "variants empty": _yaml(""),
    "variants FIFO": _with_fifo(lambda p: ["summary", "--variants", str(p)]),
    "variants missing": lambda f: ["summary", "--variants", str(f / "none.yaml")],
    "ladders 90001 x 30001": _yaml(
        "incline_deg: {start: 0, stop: 90, step: 0.001}\n"
        "rung_spacing_m: {start: 0.1, stop: 0.4, step: 0.00001}\n",
        "ladders",
    ),
    "ladders axis list NaN": _yaml("incline_deg: [.nan]\nrung_spacing_m: [0.25]\n", "ladders"),
    "ladders file of 100001 values (over 256 KiB)": _yaml(
        "incline_deg: [" + ", ".join(str(i) for i in range(100_001)) + "]\n"
        "rung_spacing_m: [0.25]\n",
        "ladders",
    ),
    "ladders axis value repeated": _yaml(
        "incline_deg: [70, 80, 70]\nrung_spacing_m: [0.25]\n", "ladders"
    ),
    "ladders incline 300": _yaml("incline_deg: [300]\nrung_spacing_m: [0.25]\n", "ladders"),
    "ladders FIFO": _with_fifo(
        lambda p: ["summary", "--variants", str(HARDWARE), "--ladders", str(p)]
    ),
}


def _results_row(variant: str, incline: float, spacing: float, seed: int) -> dict[str, object]:
    """One results row of a plan that planned nothing (every column of PLAN_COLUMNS)."""
    return {
        "variant": variant,
        "leg_pitch_extra_deg": 10.0 if variant != "stock" else 0.0,
        "shin_thickness_delta_m": 0.0,
        "finger_torque_nm": 0.8,
        "thumb_torque_nm": 1.6,
        "friction": 0.4,
        "joint_torque_scale": 1.0,
        "torso_payload_kg": 0.0,
        "incline_deg": incline,
        "rung_spacing_m": spacing,
        "seed": seed,
        "n_planned": 0,
        "mounted": False,
        "fully_solved": False,
        "plan_time_s": 1.0,
        "attempts": 1,
        "blocking_primitive": "placeHands",
        "blocking_stage": "destination",
        "blocking_constraint": "equilibrium",
        "blocking_detail": "",
        **{f"rejected_{c}": 0 for c in BLOCKING_CONSTRAINTS},
        "plan_path": "plans/p.json",
    }


def _results_dir(folder: Path, change: dict[str, object], raw: str | None = None) -> Path:
    """``folder/run/results.csv``: 2 variants x 2 ladders, the first row changed by ``change``
    (written as CSV by hand, so that values the schema refuses reach the file)."""
    run = folder / "run"
    run.mkdir(exist_ok=True)
    rows = [_results_row(v, inc, 0.25, 0) for v in ("stock", "legpitch+10") for inc in (70.0, 80.0)]
    write_results(pd.DataFrame(rows), run / "results.csv")  # valid: the schema accepts it
    rows[0].update(change)
    if raw is not None:
        (run / "results.csv").write_text(raw)
    else:
        pd.DataFrame(rows).to_csv(run / "results.csv", index=False)
    return run


def _report(change: dict[str, object], *flags: str, raw: str | None = None) -> Case:
    def case(folder: Path) -> list[str]:
        return ["report", str(_results_dir(folder, change, raw)), *flags]

    return case


REPORT_CASES: dict[str, Case] = {
    "report incline 300": _report({"incline_deg": 300.0}),
    "report spacing -0.25": _report({"rung_spacing_m": -0.25}),
    "report seed -5": _report({"seed": -5}),
    "report n_planned -1": _report({"n_planned": -1}),
    "report rejected count -3": _report({"rejected_equilibrium": -3}),
    "report plan_time_s inf": _report({"plan_time_s": float("inf")}),
    "report blocking_stage unknown": _report({"blocking_stage": "nowhere"}),
    "report --baseline nosuch": _report({}, "--baseline", "nosuch"),
    "report --out an existing file": _out_is_file("report"),
    "report empty csv": _report({}, raw=""),
    "report garbage csv": _report({}, raw="\x00\x01 not, a\ntable\n"),
    "report no results here": lambda f: ["report", str(f)],
}

ALL_CASES: dict[str, Case] = {**PLAN_FILE_CASES, **FLAG_CASES, **YAML_CASES, **REPORT_CASES}


# --- the table ---------------------------------------------------------------------------------


def _listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("name", list(ALL_CASES))
def test_bad_input_is_one_line(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch
) -> None:
    """Status 2, one stderr line, no traceback, within 10 s, nothing left behind."""
    monkeypatch.chdir(tmp_path)  # a relative --out (or any stray write) lands here
    argv = ALL_CASES[name](tmp_path)
    before = _listing(tmp_path)
    t0 = time.perf_counter()
    try:
        status = main(argv)
    except SystemExit as e:  # argparse's own errors (a flag that is not a number)
        status = e.code
    elapsed = time.perf_counter() - t0
    assert status == 2, name
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "error:" in lines[0] and "Traceback" not in err
    assert elapsed < LIMIT_S, f"{name}: {elapsed:.1f} s"
    assert _listing(tmp_path) == before


def test_case_count() -> None:
    """The closing note of issue 19 counts these."""
    counts = {
        "plan files": len(PLAN_FILE_CASES),
        "flags": len(FLAG_CASES),
        "yaml": len(YAML_CASES),
        "report": len(REPORT_CASES),
    }
    assert sum(counts.values()) == len(ALL_CASES) >= 100, counts


# A few cases end to end: the installed entry point's exit code and stderr.
SUBPROCESS_CASES = (
    "json truncated",
    "npz without torques_nm",
    "plan --time-limit nan",
    "variants alias bomb under description",
    "report incline 300",
)


@pytest.mark.parametrize("name", SUBPROCESS_CASES)
def test_python_m_ladderjax(name: str, tmp_path: Path) -> None:
    argv = ALL_CASES[name](tmp_path)
    before = _listing(tmp_path)
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "ladderjax", *argv],
        capture_output=True,
        text=True,
        timeout=SUBPROCESS_LIMIT_S,
        cwd=tmp_path,
        check=False,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ladderjax: error:"), done.stderr
    assert "Traceback" not in done.stderr
    assert time.perf_counter() - t0 < SUBPROCESS_LIMIT_S
    assert _listing(tmp_path) == before


def test_python_m_ladderjax_help() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "ladderjax", "--help"],
        capture_output=True,
        text=True,
        timeout=SUBPROCESS_LIMIT_S,
        check=False,
    )
    assert done.returncode == 0 and "validate" in done.stdout


# --- NaN never validates -------------------------------------------------------------------


def _float_arrays(plan: Plan) -> dict[str, np.ndarray]:
    """Every float array of a plan, by the name of its field (stances as ``stances.<k>``)."""
    out = {k: getattr(plan, k) for k in ("qpos", "t_s", "forces_n", "torques_nm")}
    out |= {f"stances.{k}": np.asarray(v) for k, v in plan.stances._asdict().items()}
    return {k: v for k, v in out.items() if np.asarray(v).dtype.kind == "f"}


def _with_nan(plan: Plan, field: str) -> Plan:
    value = _nan_at(np.asarray(_float_arrays(plan)[field]))
    if field.startswith("stances."):
        stances = plan.stances._replace(**{field.removeprefix("stances."): value})
        return dataclasses.replace(plan, stances=stances)
    return dataclasses.replace(plan, **{field: value})


@pytest.fixture(scope="module")
def place_hands() -> Plan:
    return load_plan(DATA / "plan_place_hands")


def test_nan_anywhere_in_a_plan_file_is_refused(place_hands: Plan, tmp_path: Path) -> None:
    """The loader refuses a NaN in any float array of the npz, naming the array."""
    with np.load(DATA / "plan_place_hands.npz") as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    floats = [k for k, a in arrays.items() if a.dtype.kind == "f"]
    assert len(floats) == 11
    shutil.copy(DATA / "plan_place_hands.json", tmp_path / "p.json")
    for name in floats:
        np.savez(tmp_path / "p.npz", **{**arrays, name: _nan_at(arrays[name])})  # pyright: ignore[reportArgumentType]
        with pytest.raises(ConfigError, match=f"p.npz: {name}\\["):
            load_plan(tmp_path / "p")


def test_plan_with_nan_never_validates_as_completed(place_hands: Plan) -> None:
    """A plan in memory (past the loader) with a NaN in any float array: never a success, no
    primitive completed. The stored plan itself completes (the control); its one rollout is
    measured again with each corrupt plan, and the issue's case (a NaN hold point, once
    "1/1 planned primitives completed") is also rolled out on its own."""
    settings = PhysicsSettings()
    ((clean,),) = rollout_plans([place_hands], None, settings)
    ok = clean.measure(settings)
    assert ok.success and ok.primitives_completed == 1
    fields = list(_float_arrays(place_hands))
    assert len(fields) == 11
    for field in fields:
        if field == "t_s":
            continue  # the time axis is structure: refused before a rollout (below)
        bad = clean._replace(plan=_with_nan(place_hands, field)).measure(settings)
        assert not bad.success and bad.primitives_completed == 0, field
        assert not any(p.completed for p in bad.primitives), field
    direct = validate_plan(_with_nan(place_hands, "stances.point_world_m"), settings=settings)
    assert not direct.success and direct.primitives_completed == 0
    assert "non-finite" in direct.reason
    with pytest.raises(SpecError, match="t_s"):
        validate_plan(_with_nan(place_hands, "t_s"), settings=settings)


# --- a torn resolved config ------------------------------------------------------------------


@pytest.mark.parametrize("resume", [False, True])
def test_torn_resolved_config_is_not_stuck(tmp_path: Path, resume: bool) -> None:
    """A kill while resolved_config.json was written leaves only its temporary file: the next
    run (fresh or --resume) starts afresh instead of refusing the folder either way."""
    out = tmp_path / "out"
    out.mkdir()
    (out / f".{RESOLVED_JSON}.tmphost-123-abcdef12").write_text('{"config": {"comm')
    prepare_dir(out, {"seeds": [0]}, {}, resume=resume)
    assert _listing(out) == [RESOLVED_JSON]
    assert json.loads((out / RESOLVED_JSON).read_text())["config"]["inputs"] == {"seeds": [0]}
    # A real entry beside it still needs --resume (nothing else changed).
    (out / f".{RESOLVED_JSON}.tmphost-9-00000000").write_text("")
    with pytest.raises(ConfigError, match="not empty"):
        prepare_dir(out, {"seeds": [0]}, {}, resume=False)
