"""``ladderjax sweep``'s planner-mode flag reaches the sweep it runs and its resolved config."""

from __future__ import annotations

from pathlib import Path

import pytest

from ladderjax import cli
from ladderjax.sweep import grid


@pytest.mark.parametrize("mode", ["batched", "sequential"])
def test_mode_flag_reaches_the_sweep(mode: str, monkeypatch, tmp_path: Path) -> None:
    seen = []

    def fake_run_sweep(spec, out, **kwargs):
        seen.append(spec)
        raise SystemExit(0)  # stop before planning

    monkeypatch.setattr("ladderjax.sweep.run_sweep", fake_run_sweep)
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--mode", mode, "--out", str(tmp_path / "out"), "--device", "cpu"])
    (spec,) = seen
    assert spec.mode == mode
    assert grid.sweep_inputs(spec)["mode"] == mode


def test_unknown_mode_is_refused(capsys) -> None:
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", "--mode", "parallel"])
    assert e.value.code == 2
    assert "--mode" in capsys.readouterr().err
