"""The seed cache: keys that change with everything a seed set depends on, atomic entries,
and setups that compute only the seed sets the cache lacks (and keep each as it finishes)."""

from __future__ import annotations

import pickle

import pytest
from sweep_inputs import write_inputs

from ladderjax.cli import main
from ladderjax.ladder.spec import LadderSpec
from ladderjax.planner import seed_cache, seed_sets
from ladderjax.planner.run import build_setup
from ladderjax.planner.seed_setup import SeedSet, leg_geometry
from ladderjax.planner.settings import PlannerSettings
from ladderjax.variants.hardware import HardwareVariant

LADDERS = (LadderSpec(incline_deg=75.0), LadderSpec(incline_deg=80.0, rung_spacing_m=0.3))
STOCK = HardwareVariant()
LEGS = HardwareVariant(name="legs", leg_pitch_extra_deg=10.0)
FINGERS = HardwareVariant(name="fingers", finger_torque_nm=4.0)
SETTINGS = PlannerSettings(n_samples=4, rungs=0, seed=0)


@pytest.fixture(autouse=True)
def no_bundle(tmp_path_factory, monkeypatch):
    """The package's bundled seed sets out of the way (each test says what it holds)."""
    empty = tmp_path_factory.mktemp("bundle")
    monkeypatch.setattr(seed_cache, "BUNDLED_DIR", empty)
    return empty


def test_keys_follow_every_input_and_the_code(monkeypatch) -> None:
    key = seed_cache.entry_key(LADDERS[0], (0.0, 0.0), 1)
    assert key == seed_cache.entry_key(LadderSpec(incline_deg=75.0), (0.0, 0.0), 1)
    others = {
        seed_cache.entry_key(LADDERS[1], (0.0, 0.0), 1),
        seed_cache.entry_key(LadderSpec(incline_deg=75.0, rung_spacing_m=0.26), (0.0, 0.0), 1),
        seed_cache.entry_key(LADDERS[0], (10.0, 0.0), 1),
        seed_cache.entry_key(LADDERS[0], (0.0, -0.015), 1),
        seed_cache.entry_key(LADDERS[0], (0.0, 0.0), 0),
    }
    assert key not in others and len(others) == 5
    monkeypatch.setattr(seed_cache, "code_fingerprint", lambda: "edited code")
    assert seed_cache.entry_key(LADDERS[0], (0.0, 0.0), 1) != key


def test_fingerprint_follows_the_seed_code_only(tmp_path, monkeypatch) -> None:
    """An edit of a module the seed computation imports (directly or through another) starts
    a fresh cache; an edit of a module it does not import keeps the entries."""
    pkg = tmp_path / "pkg"
    (pkg / "planner").mkdir(parents=True)
    (pkg / "planner" / "seed_setup.py").write_text("from ladderjax.planner.b import y\n")
    (pkg / "planner" / "b.py").write_text("from ladderjax import a\ny = 1\n")
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "planner" / "descent.py").write_text("z = 1\n")
    monkeypatch.setattr(seed_cache, "PACKAGE_DIR", pkg)
    assert [p.name for p in seed_cache.seed_sources()] == ["a.py", "b.py", "seed_setup.py"]

    def fingerprint() -> str:
        seed_cache.code_fingerprint.cache_clear()
        return seed_cache.code_fingerprint()

    try:
        first = fingerprint()
        (pkg / "planner" / "descent.py").write_text("z = 2\n")
        assert fingerprint() == first
        (pkg / "a.py").write_text("x = 2\n")
        assert fingerprint() != first
    finally:
        seed_cache.code_fingerprint.cache_clear()


def test_the_real_seed_code_is_followed() -> None:
    names = {p.relative_to(seed_cache.PACKAGE_DIR).as_posix() for p in seed_cache.seed_sources()}
    assert {"planner/seed_setup.py", "planner/seeds.py", "planner/sagittal.py"} <= names
    assert {"robot/hubo.py", "ladder/build.py", "models/scene.py"} <= names
    assert not names & {"planner/ik.py", "planner/descent.py", "planner/engine.py", "cli.py"}


def test_folder_from_the_environment(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv(seed_cache.ENV_VAR, str(tmp_path / "seeds"))
    assert seed_cache.default_dir() == tmp_path / "seeds"
    monkeypatch.setenv(seed_cache.ENV_VAR, "off")
    assert seed_cache.default_dir() is None
    monkeypatch.delenv(seed_cache.ENV_VAR)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert seed_cache.default_dir() == tmp_path / "xdg" / "ladderjax" / "seeds"


def test_entries_round_trip_and_bad_entries_are_misses(tmp_path) -> None:
    value = ({"left_foot": 1}, (2, 3), [4.0], "q")
    assert seed_cache.load(tmp_path, "k") is None
    seed_cache.store(tmp_path, "k", value)
    assert seed_cache.load(tmp_path, "k") == value
    assert [p.name for p in tmp_path.iterdir()] == ["k.pkl"]  # no temporary left behind
    (tmp_path / "k.pkl").write_bytes(pickle.dumps(value)[:10])  # truncated
    assert seed_cache.load(tmp_path, "k") is None
    # No cache, or one that cannot be written: nothing stored, no error.
    seed_cache.store(None, "k", value)
    (tmp_path / "file").write_text("")
    seed_cache.store(tmp_path / "file", "k", value)
    assert seed_cache.load(tmp_path / "file", "k") is None


class _FakeSeeds:
    """Stands in for ``seed_sets.seed_job``: records its jobs, fails on a chosen call."""

    def __init__(self, fail_at: int | None = None) -> None:
        self.jobs: list[tuple] = []
        self.fail_at = fail_at

    def __call__(self, job):
        if self.fail_at is not None and len(self.jobs) == self.fail_at:
            raise RuntimeError("killed")
        self.jobs.append(job)
        ladder, legs, rungs = job
        return SeedSet(
            {"ladder": ladder.incline_deg},  # type: ignore[arg-type]
            (legs,),  # type: ignore[arg-type]
            [rungs],  # type: ignore[arg-type]
            f"q {ladder.label} {legs}",  # type: ignore[arg-type]
            (f"note {ladder.label} {legs}",),
        )


def _setup(folder, variants=(STOCK, LEGS, FINGERS)):
    return build_setup(LADDERS, variants, SETTINGS, batch=4, seed_workers=1, cache_dir=folder)


def test_setups_compute_only_what_the_cache_lacks(tmp_path, monkeypatch) -> None:
    # Stock and fingers share the stock leg geometry: 2 ladders x 2 geometries = 4 seed sets.
    killed = _FakeSeeds(fail_at=3)
    monkeypatch.setattr(seed_sets, "seed_job", killed)
    with pytest.raises(RuntimeError, match="killed"):
        _setup(tmp_path)
    assert len(list(tmp_path.glob("*.pkl"))) == 3  # each kept as it finished

    rest = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", rest)
    setup = _setup(tmp_path)
    assert len(rest.jobs) == 1 and len(list(tmp_path.glob("*.pkl"))) == 4
    for p in setup.problems:
        assert p.q_start == f"q {p.ladder.label} {leg_geometry(p.variant)}"
    # Each computed set's infeasible-seed notes went to the cache's log once, as it was kept
    # (the killed setup's 3 too); sets taken from the cache add nothing.
    logged = (tmp_path / seed_cache.LOG_NAME).read_text().splitlines()
    expected = {f"note {p.ladder.label} {leg_geometry(p.variant)}" for p in setup.problems}
    assert len(logged) == 4 and {line.split(" ", 1)[1] for line in logged} == expected

    none = _FakeSeeds(fail_at=0)
    monkeypatch.setattr(seed_sets, "seed_job", none)
    again = _setup(tmp_path)
    assert [p.q_start for p in again.problems] == [p.q_start for p in setup.problems]
    assert len((tmp_path / seed_cache.LOG_NAME).read_text().splitlines()) == 4

    # A new leg geometry computes its own seed sets only; no cache computes every one.
    knees = HardwareVariant(name="knees", shin_thickness_delta_m=-0.015)
    more = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", more)
    _setup(tmp_path, (STOCK, knees))
    assert sorted(job[1] for job in more.jobs) == [(0.0, -0.015)] * 2
    fresh = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", fresh)
    _setup(None, (STOCK, knees))
    assert len(fresh.jobs) == 4


def test_bundled_sets_stand_behind_the_cache_folder(tmp_path, no_bundle, monkeypatch) -> None:
    seed_cache.store(no_bundle, "k", {"from": "bundle"})
    seed_cache.store(no_bundle, "both", {"from": "bundle"})
    seed_cache.store(tmp_path, "both", {"from": "folder"})
    assert seed_cache.load(tmp_path, "k") == {"from": "bundle"}
    assert seed_cache.load(tmp_path, "both") == {"from": "folder"}  # the folder wins
    assert seed_cache.load(tmp_path, "missing") is None
    assert seed_cache.load(None, "k") is None  # the cache off: computed, bundle or not
    # A setup takes a bundled set and computes only the others (nothing written to the bundle).
    job = (LADDERS[0], (0.0, 0.0), SETTINGS.rungs)
    seed_cache.store(no_bundle, seed_cache.entry_key(*job), _FakeSeeds()(job))
    fake = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", fake)
    before = sorted(p.name for p in no_bundle.iterdir())
    _setup(tmp_path / "cache", (STOCK,))
    assert [j[0] for j in fake.jobs] == [LADDERS[1]]
    assert sorted(p.name for p in no_bundle.iterdir()) == before


def test_seeds_command_computes_what_the_cache_lacks(tmp_path, monkeypatch, capsys) -> None:
    inputs = write_inputs(tmp_path)
    args = ["seeds", "--variants", str(inputs / "hw.yaml"), "--ladders", str(inputs / "grid.yaml")]
    args += ["--rungs", "0", "--workers", "1", "--cache", str(tmp_path / "cache")]
    first = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", first)
    assert main(args) == 0
    # 2 ladders x 2 leg geometries (stock, leg pitch +10 deg).
    assert sorted((j[0].rung_spacing_m, j[1]) for j in first.jobs) == [
        (0.30, (0.0, 0.0)),
        (0.30, (10.0, 0.0)),
        (0.35, (0.0, 0.0)),
        (0.35, (10.0, 0.0)),
    ]
    out = capsys.readouterr().out
    assert "seeds: 4 seed set(s), 4 computed in " in out
    assert "4 of 4 seeds are themselves infeasible" in out and seed_cache.LOG_NAME in out
    again = _FakeSeeds()
    monkeypatch.setattr(seed_sets, "seed_job", again)
    assert main([*args[:-2], "--cache", str(tmp_path / "cache"), "--variant", "stock"]) == 0
    assert again.jobs == [] and "seeds: 2 seed set(s), 0 computed" in capsys.readouterr().out
