"""Reports of a sweep's results table: schema, heatmaps, failure attribution, summary.

Data flows one way into here (results table -> report); nothing here imports the planner.
matplotlib (the ``notebook`` extra) is imported only when a figure is drawn.
"""

from .attribution import UNATTRIBUTED as UNATTRIBUTED
from .attribution import AttributionBy as AttributionBy
from .attribution import attribution_figure as attribution_figure
from .attribution import attribution_table as attribution_table
from .attribution import plot_attribution as plot_attribution
from .grip import grip_heatmap_figure as grip_heatmap_figure
from .grip import grip_summary as grip_summary
from .grip import needed_grid as needed_grid
from .grip import needed_summary as needed_summary
from .heatmaps import HEATMAP_VALUES as HEATMAP_VALUES
from .heatmaps import HeatmapGrid as HeatmapGrid
from .heatmaps import heatmap_figure as heatmap_figure
from .heatmaps import heatmap_grid as heatmap_grid
from .heatmaps import plot_heatmaps as plot_heatmaps
from .intervals import ladder_success as ladder_success
from .intervals import variant_success as variant_success
from .intervals import wilson_interval as wilson_interval
from .results_file import merge_results as merge_results
from .results_file import read_results as read_results
from .results_file import validate_results as validate_results
from .results_file import write_results as write_results
from .summary import PHYSICS_SUMMARY_COLUMNS as PHYSICS_SUMMARY_COLUMNS
from .summary import SUMMARY_COLUMNS as SUMMARY_COLUMNS
from .summary import summary_markdown as summary_markdown
from .summary import summary_table as summary_table
from .summary import write_report as write_report
from .table import BLOCKING_CONSTRAINTS as BLOCKING_CONSTRAINTS
from .table import BLOCKING_STAGES as BLOCKING_STAGES
from .table import GRIP_COLUMNS as GRIP_COLUMNS
from .table import GRIP_SETTINGS as GRIP_SETTINGS
from .table import NO_PLAN as NO_PLAN
from .table import PHYSICS_COLUMNS as PHYSICS_COLUMNS
from .table import PRIMITIVE_NAMES as PRIMITIVE_NAMES
from .table import RESULT_COLUMNS as RESULT_COLUMNS
from .table import Column as Column
from .table import has_grip as has_grip
from .table import has_physics as has_physics
from .uncertainty import intervals_figure as intervals_figure
from .uncertainty import intervals_markdown as intervals_markdown
from .uncertainty import plot_intervals as plot_intervals
