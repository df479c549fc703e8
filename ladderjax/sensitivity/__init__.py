"""Sensitivities of the feasibility check's margins to hardware parameters (issue 22, item 4).

* :mod:`.parameters`: a hardware parameter as a direction in the compiled model's fields, from
  the variant's MjSpec build at theta +- h (affine edits: exact; measured).
* :mod:`.margins`: the check's margins as a pure function of the ``mjx.Model`` and their forward
  derivatives along those directions (t* by the LP's dual solution and through the IPM).
* :mod:`.evaluate`: :class:`~.evaluate.SensitivityEngine`, one scene compiled once; derivatives
  of named margins beside finite differences through the normal variant path and check.
* :mod:`.explain`: ``ladderjax explain``: a results row's blocking margin and its sensitivities.
"""
