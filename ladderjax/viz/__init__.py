"""Visualisation: offline rerun recordings (``.rrd``) of plans, configuration sequences and
physics rollouts."""

from .cell import record_cell as record_cell
from .geoms import Frames as Frames
from .geoms import forward_frames as forward_frames
from .geoms import geom_shape as geom_shape
from .geoms import log_geom_shapes as log_geom_shapes
from .geoms import log_static_geoms as log_static_geoms
from .geoms import send_geom_poses as send_geom_poses
from .geoms import static_geoms as static_geoms
from .geoms import subtree_geoms as subtree_geoms
from .rerun_plan import FORCE_SCALE_M_PER_N as FORCE_SCALE_M_PER_N
from .rerun_plan import close_recording as close_recording
from .rerun_plan import frame_indices as frame_indices
from .rerun_plan import log_environment as log_environment
from .rerun_plan import log_robot as log_robot
from .rerun_plan import open_recording as open_recording
from .rerun_plan import record_configs as record_configs
from .rerun_plan import record_plan as record_plan
from .rerun_plan import support_polygon as support_polygon
from .rerun_plan import time_columns as time_columns
from .rerun_rollout import Contacts as Contacts
from .rerun_rollout import Phase as Phase
from .rerun_rollout import finite_records as finite_records
from .rerun_rollout import hold_points as hold_points
from .rerun_rollout import outcome_text as outcome_text
from .rerun_rollout import phases as phases
from .rerun_rollout import plan_phases as plan_phases
from .rerun_rollout import record_rollout as record_rollout
from .rerun_rollout import robot_contacts as robot_contacts
