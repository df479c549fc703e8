"""stable_jit: a new signature is traced from empty tracing caches, a seen one is not, and
emptying them keeps what is compiled (no new trace). That the engine's programs then get the
same persistent-cache key after other work is measured in benchmarks/RESULTS.md (session 26),
not here: it takes the engine's programs to show."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from ladderjax import stable_jit as sj


def test_a_new_signature_is_traced_from_empty_caches_and_a_seen_one_is_not(
    monkeypatch: pytest.MonkeyPatch,
):
    clears: list[int] = []
    traces: list[tuple[int, ...]] = []
    real_clear = sj.fresh_trace_caches

    def counting_clear() -> None:
        clears.append(len(traces))
        real_clear()

    monkeypatch.setattr(sj, "fresh_trace_caches", counting_clear)

    def f(x, scale):
        traces.append(x.shape)
        return jnp.where(x > 0, x, -x).sum() * scale

    g = sj.stable_jit(f)
    assert float(g(np.ones(3), 2.0)) == 6.0
    assert float(g(-np.ones(3), 3.0)) == 9.0  # same signature: a Python float by its type
    assert float(g(np.ones(4), 1.0)) == 4.0  # a new shape
    assert float(g(np.ones(4, np.float32), 1.0)) == 4.0  # a new dtype
    assert traces == [(3,), (4,), (4,)]
    # Each clear came right before the trace of a signature not seen before.
    assert clears == [0, 1, 2]


def test_emptied_trace_caches_keep_compiled_functions():
    traces: list[int] = []

    def f(x):
        traces.append(1)
        return jnp.remainder(jnp.take(x, jnp.arange(2)), 3.0).sum()

    g = sj.stable_jit(f)
    first = float(g(np.arange(4.0)))
    sj.fresh_trace_caches()
    again = float(g(np.arange(4.0) + 4.0))
    assert len(traces) == 1  # jax.clear_caches() would have forced a second trace
    assert (first, again) == (1.0, 3.0)  # 0 + 1, and 4 % 3 + 5 % 3


def test_a_seen_signature_is_never_traced_again_even_after_jax_drops_its_caches():
    """Each stable_jit keeps its executables: where ``jax.jit`` cannot dispatch a seen signature
    through its C++ fast path (the sensitivity engine's tangent program), emptying the tracing
    caches would cost it a new trace and lowering; ``jax.clear_caches()`` (everything, the fast
    path's entries too) stands in for that case here."""
    traces: list[int] = []

    def f(x):
        traces.append(1)
        return jnp.sin(x).sum(), x * 2

    g = sj.stable_jit(f)
    first = g(np.arange(3.0))
    jax.clear_caches()
    again = g(np.arange(3.0) + 1.0)
    assert len(traces) == 1
    np.testing.assert_allclose(np.asarray(again[1]), 2 * (np.arange(3.0) + 1.0))
    np.testing.assert_allclose(float(first[0]), float(np.sin(np.arange(3.0)).sum()))


def test_signature_tells_shapes_dtypes_and_trees_apart():
    a = sj.signature((np.ones(3), 1.0))
    assert a == sj.signature((np.zeros(3), 5.0))
    assert a != sj.signature((np.ones(3), 1))  # an int scalar traces differently
    assert a != sj.signature((np.ones((3, 1)), 1.0))
    assert a != sj.signature(((np.ones(3),), 1.0))


def test_leading_arguments_come_first_and_stay_out_of_the_signature(
    monkeypatch: pytest.MonkeyPatch,
):
    clears: list[int] = []
    monkeypatch.setattr(sj, "fresh_trace_caches", lambda: clears.append(1))
    g = sj.stable_jit(lambda w, x: w["a"] * x - w["b"], leading=({"a": 3.0, "b": 1.0},))
    assert float(g(2.0)) == 5.0
    assert float(g(4.0)) == 11.0
    assert len(clears) == 1


def test_unsigned_arguments_stay_out_of_the_signature_and_still_retrace_on_a_new_shape(
    monkeypatch: pytest.MonkeyPatch,
):
    """``n_unsigned``: a model passed per call (several of one structure) is not flattened into
    the signature; its values reach the program (no constant baked in), and were its shape to
    change, ``jax.jit`` still retraces (the result right), only without emptying the caches."""
    clears: list[int] = []
    traces: list[int] = []
    monkeypatch.setattr(sj, "fresh_trace_caches", lambda: clears.append(1))

    def f(w, x):
        traces.append(1)
        return (w["a"] * x).sum()

    g = sj.stable_jit(f, n_unsigned=1)
    assert float(g({"a": np.full(2, 3.0)}, np.ones(2))) == 6.0
    assert float(g({"a": np.full(2, 5.0)}, np.ones(2))) == 10.0  # another model, one trace
    assert (len(clears), len(traces)) == (1, 1)
    assert float(g({"a": np.full(3, 2.0)}, 1.0)) == 6.0  # x's signature changed: a clear
    assert (len(clears), len(traces)) == (2, 2)
    assert float(g({"a": np.full(4, 2.0)}, 1.0)) == 8.0  # only the unsigned shape changed
    assert (len(clears), len(traces)) == (2, 3)
