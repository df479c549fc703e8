"""``ladderjax sweep``'s planner-mode flag reaches the sweep it runs and its resolved config, and
sets the batch's default (1 in sequential mode, which evaluates one sample at a time)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ladderjax import cli
from ladderjax.sweep import spec as sweep_spec


@pytest.mark.parametrize(
    ("flags", "mode", "batch"),
    [
        ([], "batched", cli.SWEEP_BATCH),
        (["--mode", "batched"], "batched", cli.SWEEP_BATCH),
        (["--mode", "sequential"], "sequential", 1),
        (["--mode", "sequential", "--batch", "8"], "sequential", 8),
        (["--batch", "16"], "batched", 16),
    ],
)
def test_mode_flag_reaches_the_sweep(
    flags: list[str], mode: str, batch: int, monkeypatch, tmp_path: Path
) -> None:
    seen = []

    def fake_run_sweep(spec, out, **kwargs):
        seen.append((spec, kwargs))
        raise SystemExit(0)  # stop before planning

    monkeypatch.setattr("ladderjax.sweep.run_sweep", fake_run_sweep)
    with pytest.raises(SystemExit):
        cli.main(["sweep", *flags, "--out", str(tmp_path / "out"), "--device", "cpu"])
    ((spec, kwargs),) = seen
    assert spec.mode == mode and kwargs["batch"] == batch
    assert sweep_spec.sweep_inputs(spec)["mode"] == mode
    assert kwargs["record"]["execution"]["batch"] == batch


def test_unknown_mode_is_refused(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", "--mode", "parallel"])
    assert e.value.code == 2
    assert "--mode" in capsys.readouterr().err
