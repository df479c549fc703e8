"""Ladders: specs, geometry, MuJoCo models and meshes."""

from .build import LadderNames as LadderNames
from .build import RungSites as RungSites
from .build import add_ladder as add_ladder
from .build import ladder_names as ladder_names
from .build import ladder_spec as ladder_spec
from .geometry import LadderGeometry as LadderGeometry
from .geometry import RungPoints as RungPoints
from .geometry import StringerGeometry as StringerGeometry
from .geometry import ladder_geometry as ladder_geometry
from .geometry import quat_world_stringer as quat_world_stringer
from .geometry import rung_centers_m as rung_centers_m
from .geometry import rung_half_length_m as rung_half_length_m
from .geometry import rung_heights_m as rung_heights_m
from .geometry import rung_points as rung_points
from .geometry import stringer_axis as stringer_axis
from .geometry import stringer_geometry as stringer_geometry
from .geometry import stringer_length_m as stringer_length_m
from .mesh import MeshFormat as MeshFormat
from .mesh import export_ladder_mesh as export_ladder_mesh
from .mesh import ladder_mesh as ladder_mesh
from .mesh import mesh_format as mesh_format
from .spec import LadderSpec as LadderSpec
from .spec import RungSection as RungSection
from .spec import RungShape as RungShape
from .spec import StringerSection as StringerSection
