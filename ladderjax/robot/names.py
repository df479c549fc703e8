"""Names of the Hubo-II+ model's elements, the contract between the model and its users.

Joint names are the facts file's ``joints`` keys (OpenHubo names); ``HUBO_ACH_NAMES`` maps them
to the names the real robot's software uses. Body names are the facts file's ``bodies`` keys.
Planners and variants look elements up by these names, never by index.
"""

from __future__ import annotations

from typing import Literal

Side = Literal["R", "L"]
SIDES: tuple[Side, Side] = ("R", "L")

ROOT_JOINT = "root"
ROOT_BODY = "Body_Torso"

LEG_JOINTS = {s: tuple(f"{s}{j}" for j in ("HY", "HR", "HP", "KP", "AP", "AR")) for s in SIDES}
ARM_JOINTS = {s: tuple(f"{s}{j}" for j in ("SP", "SR", "SY", "EP", "WY", "WP")) for s in SIDES}
WAIST_JOINTS = ("TSY",)
NECK_JOINTS = ("NK1", "NK2")
BODY_JOINTS = (
    *WAIST_JOINTS,
    *LEG_JOINTS["R"],
    *LEG_JOINTS["L"],
    *ARM_JOINTS["R"],
    *ARM_JOINTS["L"],
    *NECK_JOINTS,
)

# Hip, knee and ankle pitch: the joints of the paper's "leg pitch +10 deg" variant, with the key
# of each in the facts file's ``leg_pitch_limits_comparison``.
LEG_PITCH_JOINTS = {
    "RHP": "hip_pitch",
    "LHP": "hip_pitch",
    "RKP": "knee_pitch",
    "LKP": "knee_pitch",
    "RAP": "ankle_pitch",
    "LAP": "ankle_pitch",
}

# Fingers: F1..F5 = index, middle, ring, pinky, thumb (facts: hands.finger_motor_mapping_openhubo).
FINGER_KEYS = {"F1": "Index", "F2": "Middle", "F3": "Ring", "F4": "Pinky", "F5": "Thumb"}
FINGER_SEGMENTS = ("proximal", "medial", "distal")
THUMB = "F5"


def finger_joint(side: Side, finger: str, knuckle: int = 1) -> str:
    """Name of a finger joint: knuckle 1 is the actuated one (``RF1``), 2 and 3 follow it."""
    return f"{side}{finger}" if knuckle == 1 else f"{side}{finger}_{knuckle}"


def finger_body(side: Side, finger: str, segment: str) -> str:
    """Name of a finger segment body, e.g. ``RF1_proximal``."""
    return f"{side}{finger}_{segment}"


FINGER_ACTUATORS = {s: tuple(finger_joint(s, f) for f in FINGER_KEYS) for s in SIDES}

# Bodies that carry the planner's contact sites.
HAND_BODY = {"R": "rightPalm", "L": "leftPalm"}
FOOT_BODY = {"R": "rightFoot", "L": "leftFoot"}
SHIN_BODY = {"R": "Body_RKP", "L": "Body_LKP"}
THIGH_BODY = {"R": "Body_RHP", "L": "Body_LHP"}
WRIST_BODY = {"R": "Body_RWP", "L": "Body_LWP"}
HEAD_BODY = "Body_NK2"
N_LEG_BANDS = 6  # collision boxes per thigh and per shin (robot/collision.py)
N_SHIN_BANDS = N_LEG_BANDS


def hand_site(side: Side, which: Literal["push", "pull", "grasp"]) -> str:
    """Hand contact sites: ``push`` (palm on a rung's top), ``pull`` (fingers behind the rung),
    ``grasp`` (the rung axis centre when the hand holds a rung of the design diameter)."""
    return f"{side.lower()}hand_{which}"


def foot_site(side: Side, which: Literal["mid", "ball", "sole"] | int) -> str:
    """Foot sites: ``ball`` (the ball of the foot, which stands on a rung), ``mid`` (mid-foot
    point), ``sole`` (sole centre frame),
    or a sole corner index 0..3 (heel-out, heel-in, toe-out, toe-in) for ground contact."""
    if isinstance(which, int):
        return f"{side.lower()}foot_corner{which}"
    return f"{side.lower()}foot_{which}"


def shin_geom(side: Side, band: int) -> str:
    """Collision boxes of the lower leg, top (knee cap) band 0 to the bottom band."""
    return f"{SHIN_BODY[side]}_shin{band}"


SHIN_GEOMS = tuple(shin_geom(s, b) for s in SIDES for b in range(N_SHIN_BANDS))
