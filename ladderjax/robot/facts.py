"""Access to the packaged Hubo-II+ facts file (``ladderjax/data/hubo2plus.yaml``).

The file is a verbatim copy of ``shared/data/hubo2plus.yaml`` (schema ``hubo2plus-facts-v1``):
every robot constant in ladderjax is read from it by key, never typed in by hand, and each
use cites its key. Units: metres, kilograms, radians, N m. Left-side bodies are listed in the
file; collision boxes and finger data of the left side are mirrors (y -> -y) of the right.
"""

from __future__ import annotations

import functools
from importlib import resources
from typing import Any, NamedTuple

import numpy as np
import yaml

from ladderjax.errors import ModelError

FACTS_SCHEMA = "hubo2plus-facts-v1"


@functools.cache
def facts() -> dict[str, Any]:
    """The parsed facts file (cached; treat as read-only).

    Raises:
        ModelError: If the packaged file is missing or has another schema.
    """
    text = resources.files("ladderjax").joinpath("data/hubo2plus.yaml").read_text()
    data = yaml.safe_load(text)
    if not isinstance(data, dict) or data.get("schema") != FACTS_SCHEMA:
        raise ModelError(f"ladderjax/data/hubo2plus.yaml: schema is not {FACTS_SCHEMA!r}")
    return data


class Box(NamedTuple):
    """An axis-aligned box in a body frame: centre and half sizes (m)."""

    centre_m: np.ndarray  # (3,)
    half_m: np.ndarray  # (3,)


def aabb_box(aabb: dict[str, Any], left: bool) -> Box:
    """Box of an AABB entry ``{min: [..], max: [..]}`` of the facts file, mirrored if ``left``.

    Args:
        aabb: An entry such as ``collision.Body_RKP.shell_aabb``.
        left: Mirror the right-side box to the left side.

    Returns:
        The box.
    """
    lo = np.array(aabb["min"], dtype=float)
    hi = np.array(aabb["max"], dtype=float)
    if left:
        lo[1], hi[1] = -hi[1], -lo[1]
    return Box(centre_m=(lo + hi) / 2, half_m=(hi - lo) / 2)


def right_name(body: str) -> str:
    """The right-side twin of a left body name (``Body_LKP`` -> ``Body_RKP``); others unchanged."""
    if body.startswith("Body_L"):
        return "Body_R" + body[len("Body_L") :]
    return body
