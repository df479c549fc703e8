"""Shared test setup: JAX's persistent compilation cache under ~/.cache, so repeated runs of
the suite reuse compiled MJX programs."""

from __future__ import annotations

from pathlib import Path

import jax

jax.config.update("jax_compilation_cache_dir", str(Path.home() / ".cache" / "ladderjax" / "jax"))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
# The feasibility check (equilibrium LP, kinematics oracles) runs in float64; enable it for the
# whole session so every test sees the same precision whatever the order.
jax.config.update("jax_enable_x64", True)
