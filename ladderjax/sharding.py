"""One-axis sharding over local devices: the planner engine's sample axis and the MJX lanes.

Both split their leading (batch) axis over a 1-D mesh of the local devices and replicate the
stacked model on each; one device (or none) means no mesh, and the unsharded code path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P

if TYPE_CHECKING:
    from jaxlib._jax import Device  # jax.Device, as a type


def axis_mesh(devices: Sequence[Device] | None, axis: str) -> Mesh | None:
    """A 1-D mesh with axis ``axis`` over ``devices``; ``None`` for none or one."""
    if devices is None or len(devices) <= 1:
        return None
    return Mesh(np.asarray(list(devices), dtype=object), (axis,))


def replicated_and_split(mesh: Mesh) -> tuple[NamedSharding, NamedSharding]:
    """(replicated on every device, split along the mesh's one axis) on ``mesh``."""
    return NamedSharding(mesh, P()), NamedSharding(mesh, P(mesh.axis_names[0]))
