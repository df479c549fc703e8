"""One scratch ``mujoco.MjData`` per model for the planners' host kinematics.

The planner coroutines compute forward kinematics on the host between engine rounds (the CoM
of a seed, the moving limbs' frames along a path, legs around rungs). A fresh ``MjData`` costs
~0.6 ms on this project's 2-core Xeon, more than the kinematics (~4 us), and hundreds are made
per problem; :func:`scratch_data` hands out one per model instead. Callers set ``qpos``, run
their kinematics and read the results before they yield (the coroutines of one process run in
one thread, one at a time between yields); nothing may hold on to it across a yield or share it
between threads.
"""

from __future__ import annotations

import weakref

import mujoco

_DATA: weakref.WeakKeyDictionary[mujoco.MjModel, mujoco.MjData] = weakref.WeakKeyDictionary()


def scratch_data(model: mujoco.MjModel) -> mujoco.MjData:
    """The scratch ``MjData`` of ``model`` (made on first use, dropped with the model)."""
    data = _DATA.get(model)
    if data is None:
        data = _DATA[model] = mujoco.MjData(model)
    return data
