"""The planner's default work budget (no imports: the CLI reads it for its help text).

A problem's budget is counted in work, not in wall-clock seconds: ``DEFAULT_ATTEMPTS``
attempts (restarts of the randomized sequential descent from the top), each drawing the
paper's 50 samples per inner step. The same seed then gives the same plan on a laptop, a busy
CI machine and a GPU, in batched mode for any chunk or batch size. Our choice of the number:
with it one problem of the paper's grid takes about the paper's 60 s cutoff on a 2-core CPU in
sequential mode (README, "The planner"). A wall-clock cutoff stays available as an option
(``PlannerSettings.time_limit_s``, ``--time-limit``).
"""

DEFAULT_ATTEMPTS = 16
