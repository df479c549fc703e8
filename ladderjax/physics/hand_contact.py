"""Hard hand contacts for rollouts: the hands' geoms decide the parameters of their contacts.

The robot build leaves every contact at MuJoCo's defaults, which are scale-free: a contact's
stiffness follows the effective mass of the bodies it touches, so the light phalanges of a
squeezing hand let the rung sink a centimetre and more into them and the closed hand settles
far from the planned palm pose (:class:`.settings.HandContact`, benchmarks/grasp_drift.py).
Here every geom of a hand (the subtree of its wrist-pitch body: housing, palm plate, finger
boxes and tips) gets contact priority 1 and the settings' ``solref`` / ``solimp``, so those are
what its contacts with the world use (a geom of higher priority sets condim, friction, solref
and solimp of the contact; its friction is the validation friction already). Explicit contact
pairs (``contacts = "pairs"``) carry their own parameters: a pair of a hand geom gets the same.
"""

from __future__ import annotations

import mujoco

from ladderjax.physics.settings import HandContact
from ladderjax.robot.names import SIDES, WRIST_BODY

HAND_PRIORITY = 1


def hand_geom_names(spec: mujoco.MjSpec) -> list[str]:
    """Names of every geom of both hands (the subtrees of the wrist-pitch bodies)."""
    names: list[str] = []
    for side in SIDES:
        wrist = spec.body(WRIST_BODY[side])
        names += [geom.name for geom in wrist.find_all(mujoco.mjtObj.mjOBJ_GEOM)]
    return names


def hand_solref(contact: HandContact, timestep_s: float) -> list[float]:
    """``solref`` (time constant s, damping ratio) of the hand contacts at ``timestep_s``."""
    return [contact.timeconst_steps * timestep_s, contact.dampratio]


def harden_hand_contacts(spec: mujoco.MjSpec, contact: HandContact) -> int:
    """Give the hands' geoms and their explicit pairs ``contact``'s parameters (in place).

    Call it after the time step is set and after explicit pairs are added.

    Args:
        spec: A validation scene spec.
        contact: The hand contact parameters.

    Returns:
        The number of geoms edited.
    """
    solref = hand_solref(contact, float(spec.option.timestep))
    solimp = [*contact.solimp, 0.5, 2.0]  # MuJoCo's default midpoint and power
    names = set(hand_geom_names(spec))
    for name in names:
        geom = spec.geom(name)
        geom.priority = HAND_PRIORITY
        geom.solref = solref
        geom.solimp = solimp
    for pair in spec.pairs:
        if pair.geomname1 in names or pair.geomname2 in names:
            pair.solref = solref
            pair.solimp = solimp
    return len(names)
