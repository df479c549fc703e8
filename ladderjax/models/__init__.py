"""The generated models: scenes (robot + ladder) built with MjSpec, a grid of them compiled and
stacked for MJX, the committed MJCF export, and the ``ladderjax summary`` description.

- :mod:`~ladderjax.models.scene`: one scene, the Hubo-II+ (one variant) before one ladder.
- :mod:`~ladderjax.models.grid`: a (ladder x variant) grid compiled and stacked for MJX.
- :mod:`~ladderjax.models.export`: ``models/mjcf/`` (MJCF and ladder meshes).
- :mod:`~ladderjax.models.describe`: ``ladderjax summary`` (build, stack, describe).
"""
