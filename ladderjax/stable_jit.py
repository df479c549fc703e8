"""``jax.jit`` whose programs get the same persistent-cache key in every process.

JAX's persistent compilation cache keys a program on its lowered module. The module of a large
program is not a function of the program alone: JAX keeps the jaxprs it traced for its own
nested helpers (``jnp.where``'s ``_where``, ``remainder``, ``_take``, ...) in bounded caches
shared by every trace of the process, and how many copies of a helper a module holds depends on
which of those the process traced before. The engine's IK program traced after another setup's
programs lowers to a module with one more ``_where`` than in a fresh process, so a second
process, or the same one after other work, misses entries compiled minutes earlier (62 s of
the suite's compile, benchmarks/RESULTS.md, session 25).

:func:`stable_jit` traces every new signature from empty tracing caches
(:func:`fresh_trace_caches`), so the module, and the key, no longer depend on history. Emptying
them must not cost the other functions a new trace: ``jax.jit`` dispatches a function's seen
signatures through its C++ fast path only where the executable allows it (not the sensitivity
engine's tangent program, whose output holds a constant), and otherwise through the Python
caches just emptied, so it would trace and lower again (28 s of the sensitivity tests, session
29). So each stable_jit keeps the executable it compiled per signature
(``jit(...).lower(...).compile()``, through the persistent cache as ``jax.jit`` would) and calls
that: a seen signature is never traced again.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

import jax
import numpy as np


def fresh_trace_caches() -> None:
    """Empty JAX's tracing and lowering caches (``jax._src.util.clear_all_caches``), keeping
    its compiled executables (``jax.clear_caches`` would drop those too). A JAX without that
    function keeps its caches: keys may then depend on history again, results never do."""
    from jax._src import util

    clear = getattr(util, "clear_all_caches", None)
    if callable(clear):
        clear()


def signature(args: tuple[Any, ...]) -> Hashable:
    """What a jitted function's trace depends on: the arguments' tree and each leaf's type,
    shape, dtype and weak type (a Python scalar is traced by its type, not its value)."""
    leaves, treedef = jax.tree_util.tree_flatten(args)
    return treedef, tuple(
        (type(x), np.shape(x), getattr(x, "dtype", None), getattr(x, "weak_type", None))
        for x in leaves
    )


def stable_jit(
    fun: Callable[..., Any], leading: tuple[Any, ...] = (), n_unsigned: int = 0, **jit_kwargs: Any
) -> Callable[..., Any]:
    """``jax.jit(fun, **jit_kwargs)`` that empties the tracing caches before it traces a
    signature it has not seen (:func:`signature`; positional arguments only).

    Args:
        fun: The function.
        leading: Arguments passed first on every call, the same objects each time (a model):
            the returned function takes the others, and only theirs enter the signature (a
            large pytree's flattening costs milliseconds a call).
        n_unsigned: The first ``n_unsigned`` arguments of each call (after ``leading``) stay out
            of the signature too: arguments whose tree and shapes the caller keeps the same on
            every call (a model passed per call, one of several of the same structure). Were
            they to change, the kept executable would refuse them and ``jax.jit`` trace them
            anew (results stay right); only the tracing caches would not be emptied first.
        **jit_kwargs: ``jax.jit``'s options (shardings), over all of ``fun``'s arguments.
    """
    jitted = jax.jit(fun, **jit_kwargs)
    compiled: dict[Hashable, Any] = {}

    def call(*args: Any) -> Any:
        key = signature(args[n_unsigned:])
        program = compiled.get(key)
        if program is None:
            fresh_trace_caches()
            program = compiled[key] = jitted.lower(*leading, *args).compile()
        try:
            return program(*leading, *args)
        except TypeError:
            # An unsigned argument's tree or shapes changed (the caller's promise broken):
            # jax.jit traces it anew, as it would without this cache.
            return jitted(*leading, *args)

    return call
