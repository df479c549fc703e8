"""One exception hierarchy for ladderjax.

Every error raised on bad input is a :class:`LadderjaxError`. Its message is one line that names
the field (and the file, when the value came from one), the value given and what is allowed, so a
user never has to read a traceback from inside MuJoCo or JAX.
"""

from __future__ import annotations

from typing import Any


class LadderjaxError(Exception):
    """Base class of every error ladderjax raises on purpose."""


class SpecError(LadderjaxError, ValueError):
    """A spec (ladder, robot build, hardware variant) holds a value outside what is allowed."""


class ConfigError(LadderjaxError, ValueError):
    """A YAML config file is missing, malformed, or holds an unknown key or a bad value."""


class ModelError(LadderjaxError, RuntimeError):
    """A model could not be built, compiled or stacked (e.g. variants of different structure)."""


def field_error(
    cls: type[LadderjaxError], field: str, value: Any, allowed: str, where: str = ""
) -> LadderjaxError:
    """Build a one-line error naming ``field``, the ``value`` given and what is ``allowed``.

    Args:
        cls: The error class to instantiate.
        field: Dotted name of the field, e.g. ``"rung.diameter_m"``.
        value: The value that was given.
        allowed: Human-readable description of the allowed values, e.g. ``"> 0"``.
        where: Optional location prefix, e.g. ``"configs/hardware.yaml: variants[2]"``.

    Returns:
        An instance of ``cls`` (raise it), with ``field``, ``value`` and ``allowed`` attributes.
    """
    err = cls(field_message(field, value, allowed, where))
    err.field, err.value, err.allowed = field, value, allowed  # type: ignore[attr-defined]
    return err


def field_message(field: str, value: Any, allowed: str, where: str = "") -> str:
    """The one-line message of :func:`field_error` (for error classes that build their own)."""
    prefix = f"{where}: " if where else ""
    return f"{prefix}{field} = {value!r} is not allowed; expected {allowed}"
