"""Physics validation of plans (method.md, "Physics validation"): execute a plan with the
robot's position servos and closing fingers in MuJoCo C or MJX, and measure what happened.

Public API, one name per line.
"""

from .failure import FAILURE_MODES as FAILURE_MODES
from .failure import FailureMode as FailureMode
from .failure import FailureThresholds as FailureThresholds
from .failure import FailureTrace as FailureTrace
from .failure import first_failure as first_failure
from .grasp import HandDrift as HandDrift
from .grasp import closing_drift as closing_drift
from .grasp import placed_hands as placed_hands
from .grip import GripResult as GripResult
from .grip import grip_strength as grip_strength
from .model import physics_model as physics_model
from .model import physics_spec as physics_spec
from .outcome import Outcome as Outcome
from .outcome import PrimitiveOutcome as PrimitiveOutcome
from .outcome import UnplannedContact as UnplannedContact
from .settings import HandContact as HandContact
from .settings import PhysicsSettings as PhysicsSettings
from .settings import Thresholds as Thresholds
from .validate import Rollout as Rollout
from .validate import rollout_plans as rollout_plans
from .validate import validate_plan as validate_plan
from .validate import validate_plans as validate_plans
