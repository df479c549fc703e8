"""Configs: YAML files parsed strictly into frozen dataclasses (hardware variants, ladder grids)."""

from .grid import LadderGrid as LadderGrid
from .grid import axis_range as axis_range
from .grid import load_grid as load_grid
from .hardware import HardwareConfig as HardwareConfig
from .hardware import load_hardware as load_hardware
from .hardware import variants_by_name as variants_by_name
from .strict import from_mapping as from_mapping
from .strict import load_yaml as load_yaml
