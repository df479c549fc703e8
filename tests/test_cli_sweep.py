"""``ladderjax sweep``'s planner-mode flag reaches the sweep it runs and its resolved config, and
sets the batch's default (1 in sequential mode, which evaluates one sample at a time): the grid
planner of the sweep gets the mode and the batch, and the resolved config records them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ladderjax import cli
from ladderjax.sweep import RESOLVED_JSON, GridPlanner
from ladderjax.sweep import spec as sweep_spec


@pytest.mark.parametrize(
    ("flags", "mode", "batch"),
    [
        ([], "sequential", 1),
        (["--mode", "batched"], "batched", cli.SWEEP_BATCH),
        (["--mode", "sequential"], "sequential", 1),
        (["--mode", "sequential", "--batch", "8"], "sequential", 8),
        (["--mode", "batched", "--batch", "16"], "batched", 16),
    ],
)
def test_mode_flag_reaches_the_sweep(
    flags: list[str], mode: str, batch: int, monkeypatch, tmp_path: Path
) -> None:
    seen = []

    def fake_plan(self: GridPlanner, problems):
        seen.append((self.spec, self.batch))
        raise SystemExit(0)  # stop before planning (the resolved config is written by now)

    monkeypatch.setattr(GridPlanner, "__call__", fake_plan)
    out = tmp_path / "out"
    with pytest.raises(SystemExit):
        # One worker: this process's (patched) planner plans, not a spawned worker's.
        cli.main(["sweep", *flags, "--workers", "1", "--out", str(out), "--device", "cpu"])
    ((spec, planner_batch),) = seen
    assert spec.mode == mode and planner_batch == batch
    assert sweep_spec.sweep_inputs(spec)["mode"] == mode
    config = json.loads((out / RESOLVED_JSON).read_text())["config"]
    assert config["inputs"]["mode"] == mode
    assert config["execution"]["batch"] == batch
    assert config["execution"]["device"] == "cpu" and config["execution"]["backend"] == "local"
    assert config["execution"]["workers"] == 1
    # A chunk per problem in sequential mode (they are planned one after another anyway).
    assert config["execution"]["chunk"] == (1 if mode == "sequential" else 4)


def test_unknown_mode_is_refused(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", "--mode", "parallel"])
    assert e.value.code == 2
    assert "--mode" in capsys.readouterr().err


def test_first_seed_flag_names_the_sweeps_seeds(monkeypatch, tmp_path: Path) -> None:
    """``--first-seed 2 --seeds 3``: seeds 2, 3 and 4 (more seeds of an earlier sweep), in the
    spec and its resolved config; a negative first seed is refused in one line."""
    seen = []

    def fake_plan(self: GridPlanner, problems):
        seen.append(self.spec)
        raise SystemExit(0)

    monkeypatch.setattr(GridPlanner, "__call__", fake_plan)
    out = tmp_path / "out"
    with pytest.raises(SystemExit):
        cli.main(
            ["sweep", "--first-seed", "2", "--seeds", "3", "--workers", "1", "--out", str(out)]
        )
    (spec,) = seen
    assert spec.seeds == (2, 3, 4)
    assert sweep_spec.sweep_inputs(spec)["seeds"] == [2, 3, 4]
    config = json.loads((out / RESOLVED_JSON).read_text())["config"]
    assert config["inputs"]["seeds"] == [2, 3, 4]


def test_negative_first_seed_is_refused(capsys) -> None:
    assert cli.main(["sweep", "--first-seed", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--first-seed = -1" in err


def test_overlap_in_sequential_mode_is_refused(capsys, tmp_path: Path) -> None:
    """``--overlap`` drives batched planners: with the default sequential mode, one line naming
    the flag, before anything is planned."""
    out = tmp_path / "out"
    assert cli.main(["sweep", "--overlap", "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--overlap = True" in err and "--mode sequential" in err
