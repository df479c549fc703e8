"""The resolved config written beside every result: inputs, versions and seeds."""

from __future__ import annotations

import dataclasses
import json
import platform
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

_PACKAGES = ("ladderjax", "mujoco", "mujoco-mjx", "jax", "jaxlib", "numpy", "mink")


def versions() -> dict[str, str]:
    """Installed versions of the packages a result depends on."""
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, Path):
        return str(value)
    return value


def write_resolved(path: str | Path, **config: Any) -> Path:
    """Write ``config`` (dataclasses and plain values) with versions as JSON to ``path``.

    Args:
        path: Target file; its folder is created.
        **config: Named inputs of the run (specs, variants, grid, seeds, command line).

    Returns:
        The written path.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"config": _plain(config), "versions": versions()}
    out.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    return out
