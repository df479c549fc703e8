"""Stack models of one structure into one batched ``mjx.Model`` with its ``in_axes``.

Why compile each variant (or ladder) and stack, instead of editing arrays of one model: MuJoCo
derives constants from sizes and masses at compile time (subtree masses, inertia-based actuator
damping, geom bounding radii, ...); editing ``geom_size`` or ``body_mass`` in place would leave
them stale. Compiling each through MjSpec keeps them right; stacking then batches exactly the
arrays that differ.

Speed: ``mjx.put_model`` spends ~70 ms per model validating collision pairs, which would cost
~90 s for the paper's 336 ladders x 4 variants. Models of one structure pass or fail that
validation together, so only the first model goes through ``mjx.put_model``; the others are
filled into its (host) copy field by field from their ``MjModel`` arrays, the way
``mjx.put_model`` fills them. ``tests/test_stack.py`` checks that this equals ``mjx.put_model``
leaf for leaf. Models with meshes or tendon wraps (whose MJX data is derived further) take the
slow path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, NamedTuple

import jax
import mujoco
import numpy as np
from mujoco import mjx

from ladderjax.errors import ModelError

# Integer arrays that define a model's structure; two models stack only if these agree.
_STRUCTURE_ARRAYS = (
    "body_parentid",
    "body_jntnum",
    "body_geomnum",
    "jnt_type",
    "jnt_bodyid",
    "geom_type",
    "geom_bodyid",
    "geom_contype",
    "geom_conaffinity",
    "site_bodyid",
    "actuator_trntype",
    "actuator_trnid",
    "eq_type",
)
_STRUCTURE_SIZES = ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "nsite", "neq", "nkey", "npair")
_OPTION_FIELDS = ("timestep", "integrator", "cone", "solver", "iterations", "ls_iterations")


def structure_signature(model: mujoco.MjModel) -> tuple[Any, ...]:
    """Sizes and structural integer arrays of a model, comparable with ``==``."""
    sizes = tuple(int(getattr(model, n)) for n in _STRUCTURE_SIZES)
    arrays = tuple(np.asarray(getattr(model, n)).tobytes() for n in _STRUCTURE_ARRAYS)
    options = tuple(np.asarray(getattr(model.opt, n)).tobytes() for n in _OPTION_FIELDS)
    return sizes + arrays + options + (model.names,)


def check_same_structure(models: Sequence[mujoco.MjModel], labels: Sequence[str]) -> None:
    """Raise :class:`ModelError` naming the first model whose structure differs from the first.

    Args:
        models: Compiled models.
        labels: One label per model for the error message.
    """
    if not models:
        raise ModelError("no models to stack: expected at least one")
    ref = structure_signature(models[0])
    names = (*_STRUCTURE_SIZES, *_STRUCTURE_ARRAYS, *(f"opt.{n}" for n in _OPTION_FIELDS), "names")
    for model, label in zip(models[1:], labels[1:], strict=True):
        sig = structure_signature(model)
        if sig != ref:
            field = next(n for n, a, b in zip(names, ref, sig, strict=True) if a != b)
            raise ModelError(
                f"model {label!r} differs in structure from {labels[0]!r} ({field}); "
                "only parametric variants stack: expected the same bodies, joints and geoms"
            )


def host_model(model: mujoco.MjModel, template: mjx.Model | None = None) -> mjx.Model:
    """An ``mjx.Model`` with numpy leaves (not yet on a device).

    Args:
        model: The compiled model.
        template: Host copy of ``mjx.put_model`` of a model of the same structure; when given
            (and the model has no meshes or wraps), its fields are refilled from ``model``
            instead of running ``mjx.put_model`` again.

    Returns:
        The host model; ``jax.device_put`` puts it on a device.
    """
    if template is None or model.nmesh or model.nwrap:
        return jax.device_get(mjx.put_model(model))
    top: dict[str, Any] = {}
    for f in dataclasses.fields(template):  # pyright: ignore[reportArgumentType]
        if f.name in ("opt", "stat", "_impl"):
            continue
        old = getattr(template, f.name)
        new = getattr(model, f.name)
        if isinstance(old, np.ndarray):
            top[f.name] = np.asarray(new, dtype=old.dtype).reshape(old.shape)
        else:
            top[f.name] = new
    stat_fields = dataclasses.fields(template.stat)  # pyright: ignore[reportArgumentType]
    stat = template.stat.replace(
        **{
            f.name: np.asarray(
                getattr(model.stat, f.name), dtype=np.asarray(getattr(template.stat, f.name)).dtype
            )
            for f in stat_fields
        }
    )
    impl = template._impl  # pyright: ignore[reportPrivateUsage]
    impl = impl.replace(
        dof_hasfrictionloss=np.asarray(model.dof_frictionloss > 0),
        tendon_hasfrictionloss=np.asarray(model.tendon_frictionloss > 0),
        geom_rbound_hfield=np.array(model.geom_rbound),
    )
    return template.replace(**top, stat=stat, _impl=impl)


def _unify_statics(models: list[mjx.Model]) -> list[mjx.Model]:
    """Make the static (hashed, non-array) metadata that MJX derives from sizes agree.

    MJX keeps a few arrays as static pytree metadata, so models that differ in them would not
    stack even with one structure. Each is replaced by a value that is correct for every model:

    * ``geom_rbound_hfield`` (broad-phase bounding radii): the elementwise maximum, a looser
      bound that can only keep more candidate pairs, never drop a contact;
    * ``*_sameframe`` (shortcuts taken when a frame coincides with its body's, e.g. a vertical
      ladder's stringers): 0 ("not the same frame") wherever the models disagree, which makes
      MJX compute the full transform, exact for all of them.
    """
    impls = [m._impl for m in models]  # pyright: ignore[reportPrivateUsage]
    if hasattr(impls[0], "geom_rbound_hfield"):
        rbound = np.max(np.stack([np.asarray(i.geom_rbound_hfield) for i in impls]), axis=0)
        impls = [i.replace(geom_rbound_hfield=rbound) for i in impls]
    updates: dict[str, np.ndarray] = {}
    for name in ("body_sameframe", "geom_sameframe", "site_sameframe"):
        if not hasattr(models[0], name):
            continue
        values = np.stack([np.asarray(getattr(m, name)) for m in models])
        agree = np.all(values == values[0], axis=0)
        updates[name] = np.where(agree, values[0], 0).astype(values.dtype)
    return [m.replace(_impl=i, **updates) for m, i in zip(models, impls, strict=True)]


def adopt_statics(stacked: StackedModel, like: StackedModel) -> StackedModel | None:
    """``stacked`` with the static metadata of ``like`` (another stack of the same structure),
    where that metadata is correct for it as :func:`_unify_statics` defines it: every
    ``*_sameframe`` entry equal to ``stacked``'s or 0 (the full transform), every bounding
    radius at least ``stacked``'s. The two then have one pytree structure, so that programs
    traced for ``like`` (the model an argument) serve ``stacked`` without a new trace.

    Returns:
        The stack with ``like``'s statics, or ``None`` where they are not correct for it (or
        the structures differ otherwise).
    """
    model, ref = stacked.model, like.model
    updates: dict[str, np.ndarray] = {}
    for name in ("body_sameframe", "geom_sameframe", "site_sameframe"):
        if not hasattr(model, name):
            continue
        own, theirs = np.asarray(getattr(model, name)), np.asarray(getattr(ref, name))
        if own.shape != theirs.shape or not np.all((theirs == own) | (theirs == 0)):
            return None
        updates[name] = theirs
    impl, ref_impl = model._impl, ref._impl  # pyright: ignore[reportPrivateUsage]
    if hasattr(impl, "geom_rbound_hfield"):
        own, theirs = np.asarray(impl.geom_rbound_hfield), np.asarray(ref_impl.geom_rbound_hfield)
        if own.shape != theirs.shape or not np.all(theirs >= own):
            return None
        impl = impl.replace(geom_rbound_hfield=ref_impl.geom_rbound_hfield)
    adopted = model.replace(_impl=impl, **updates)
    treedef = jax.tree_util.tree_structure(adopted)
    if treedef != jax.tree_util.tree_structure(ref):
        return None
    axes = jax.tree_util.tree_leaves(stacked.in_axes, is_leaf=lambda x: x is None)
    return stacked._replace(model=adopted, in_axes=jax.tree_util.tree_unflatten(treedef, axes))


def with_statics_of(stacked: StackedModel, others: StackedModel) -> StackedModel:
    """``stacked`` (one structure) with the unified statics of ``others``, a stack of models of
    that structure that includes ``stacked``'s (:func:`_unify_statics`: correct for each of
    them), so that stacks of any of those models can :func:`adopt_statics` it.

    Raises:
        ModelError: ``others``' statics are not correct for ``stacked`` (its models are not
            among those ``others`` unified).
    """
    out = adopt_statics(stacked, others)
    if out is None:
        raise ModelError("the stack's models are not among those whose statics were unified")
    return out


class StackedModel(NamedTuple):
    """A batched ``mjx.Model`` and the ``in_axes`` that vmap over it.

    Attributes:
        model: Leaves that differ between the stacked models have a leading batch axis.
        in_axes: Same pytree structure; 0 where batched, None where shared.
        size: Number of stacked models.
    """

    model: mjx.Model
    in_axes: Any
    size: int


def stack_models(
    models: Sequence[mujoco.MjModel], labels: Sequence[str] | None = None
) -> StackedModel:
    """Put the models on the default device as one batched ``mjx.Model``.

    Args:
        models: Compiled models of one structure.
        labels: Names for error messages (default: indices).

    Returns:
        The stacked model.

    Raises:
        ModelError: If the structures differ.
    """
    labels = list(labels) if labels is not None else [str(i) for i in range(len(models))]
    check_same_structure(models, labels)
    template = host_model(models[0])
    hosts = _unify_statics([template, *(host_model(m, template) for m in models[1:])])
    flat = [jax.tree_util.tree_flatten(h) for h in hosts]
    treedef = flat[0][1]
    for (_, td), label in zip(flat[1:], labels[1:], strict=True):
        if td != treedef:
            raise ModelError(f"model {label!r} has MJX metadata that differs from {labels[0]!r}")
    stacked_leaves, axes = [], []
    for i in range(len(flat[0][0])):
        column = [np.asarray(f[0][i]) for f in flat]
        same = all(c.shape == column[0].shape and np.array_equal(c, column[0]) for c in column[1:])
        stacked_leaves.append(column[0] if same else np.stack(column))
        axes.append(None if same else 0)
    model = jax.device_put(jax.tree_util.tree_unflatten(treedef, stacked_leaves))
    in_axes = jax.tree_util.tree_unflatten(treedef, axes)
    return StackedModel(model=model, in_axes=in_axes, size=len(models))
