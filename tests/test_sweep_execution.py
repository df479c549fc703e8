"""A sweep's execution choices (``ladderjax.sweep.execution``): checked once, recorded beside
the results. Bad values are one-line errors naming the command line's flag; the record holds
what the resolved config needs to rerun the sweep the same way."""

from __future__ import annotations

from pathlib import Path

import pytest
import sweep_inputs

from ladderjax.errors import ConfigError, LadderjaxError
from ladderjax.sweep import Execution, SweepPhysics, SweepSpec, launch_sweep
from ladderjax.sweep.execution import execution_record


@pytest.fixture(scope="module")
def inputs(tiny_inputs: Path) -> Path:
    return tiny_inputs


def tiny_spec(inputs: Path, physics: SweepPhysics | None = None) -> SweepSpec:
    return sweep_inputs.tiny_spec(inputs, seeds=(0,), physics=physics)


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"chunk": 0}, "--chunk = 0 is not allowed; expected an integer >= 1"),
        ({"chunk": True}, "--chunk = True"),
        ({"batch": 0}, "--batch = 0"),
        ({"window": 0}, "--window = 0 is not allowed; expected an integer >= 1"),
        ({"backend": "ray", "window": 2}, "--window = 2 is not allowed; expected 1 with --back"),
        ({"devices": 0}, "--devices = 0"),
        ({"devices": "some"}, "--devices = 'some'"),
        ({"physics_threads": 0}, "--physics-threads = 0"),
        ({"backend": "dask"}, "--backend = 'dask'"),
        ({"platform": "tpu"}, "--device = 'tpu'"),
        (
            {"address": "h:1"},
            "--address = 'h:1' is not allowed; expected it only with --backend ray",
        ),
        ({"task_gpus": 1.0}, "--task-gpus = 1.0 is not allowed; expected it only with --backend"),
        (
            {"backend": "ray", "task_cpus": -1.0},
            "--task-cpus = -1.0 is not allowed; expected a number >= 0",
        ),
        ({"backend": "ray", "task_gpus": float("nan")}, "--task-gpus = nan"),
        ({"backend": "ray", "max_retries": -1}, "max_retries = -1"),
        ({"workers": 0}, "--workers = 0 is not allowed; expected an integer >= 1"),
        ({"workers": "many"}, "--workers = 'many'"),
        ({"backend": "ray", "workers": 2}, "--workers = 2 is not allowed; expected 1 with --back"),
        ({"window": 2, "workers": 2}, "--workers = 2 is not allowed; expected 1 with --window"),
        ({"overlap": True, "workers": 2}, "--workers = 2 is not allowed; expected 1 with --over"),
        ({"overlap": True, "backend": "ray"}, "--overlap = True is not allowed; expected off wi"),
    ],
)
def test_bad_execution_is_one_line_naming_the_flag(fields: dict, words: str) -> None:
    with pytest.raises(ConfigError) as e:
        Execution(**fields)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_execution_record(inputs: Path) -> None:
    plain, validated = tiny_spec(inputs), tiny_spec(inputs, SweepPhysics())
    local = Execution(chunk=4, batch=16, platform="cpu", devices=2, physics_threads=3)
    assert execution_record(local, plain) == {
        "chunk": 4,
        "batch": 16,
        "window": 1,
        "overlap": False,
        "workers": 1,
        "device": "cpu",
        "backend": "local",
        "devices": 2,
    }
    assert execution_record(local, validated)["physics_threads"] == 3  # only with physics
    assert execution_record(Execution(workers=3), plain)["workers"] == 3
    ray = Execution(backend="ray", address="auto", task_cpus=2.0)
    record = execution_record(ray, plain)
    assert (record["backend"], record["address"], record["devices"]) == ("ray", "auto", "all")
    assert "physics_threads" not in record


def test_window_needs_a_grid_planner(inputs: Path, tmp_path: Path) -> None:
    """``--window`` drives a grid planner's coroutines on its engine: a stub planner in its
    place is refused before the results folder is touched."""
    out = tmp_path / "out"
    with pytest.raises(LadderjaxError, match="--window"):
        launch_sweep(tiny_spec(inputs), out, Execution(window=2), planner=lambda chunk: [])
    assert not out.exists()
