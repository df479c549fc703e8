"""Strict YAML -> frozen dataclass parsing.

A config file is data: :func:`load_yaml` reads it (any problem is one :class:`ConfigError` line
naming the file, with the line number for a syntax error) and :func:`from_mapping` builds a frozen
dataclass from the mapping, using the dataclass's fields and type hints. Unknown keys, missing
required keys and wrong types are errors, and so is a :class:`SpecError` from the dataclass's own
validation; each message names the location, e.g. ``configs/hardware.yaml: variants[2].friction``.

A location (``where``) is the file name, optionally followed by ``": "`` and a key path; build
child locations with :func:`at_key` and :func:`at_index`.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import reprlib
import types
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

import yaml

from ladderjax.errors import ConfigError, SpecError

T = TypeVar("T")

_MAX_REPR = 80


def at_key(where: str, key: str) -> str:
    """Location of ``key`` inside the mapping at ``where``.

    Args:
        where: A file name (``"a.yaml"``) or a file name and key path (``"a.yaml: base"``).
        key: The key.

    Returns:
        ``"a.yaml: key"`` or ``"a.yaml: base.key"``.
    """
    return f"{where}.{key}" if ": " in where else f"{where}: {key}"


def at_index(where: str, index: int) -> str:
    """Location of item ``index`` of the list at ``where`` (``"a.yaml: variants[2]"``)."""
    return f"{where}[{index}]" if ": " in where else f"{where}: [{index}]"


# A bounded repr: it looks at a few items of a few levels only, so a value of any size (a long
# list, a billion-laughs alias bomb of nested lists) is summarised in microseconds.
_SHORT = reprlib.Repr()
_SHORT.maxlevel = 3
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxset = _SHORT.maxdict = 6
_SHORT.maxstring = _SHORT.maxother = _MAX_REPR
_SHORT.maxlong = 40

# Limits of a YAML document: nesting depth, nodes after expanding aliases, file size.
MAX_DEPTH = 50
MAX_NODES = 1_000_000
MAX_BYTES = 256 * 1024  # a config is a few KB; PyYAML parses ~20k scalars a second


def short_repr(value: object) -> str:
    """A repr of ``value`` on one line, shortened to about 80 characters (large or deeply
    nested values are summarised, never repr'd in full)."""
    text = " ".join(_SHORT.repr(value).split())
    return text if len(text) <= _MAX_REPR else text[: _MAX_REPR - 3] + "..."


def one_line(error: BaseException) -> str:
    """The message of ``error`` on one line."""
    return " ".join(str(error).split())


class _LimitError(yaml.MarkedYAMLError):
    """A document over one of the limits (depth, nodes after aliases)."""


class _StrictLoader(yaml.SafeLoader):
    """A safe loader that rejects a key given twice in one mapping (PyYAML keeps the last) and
    nesting deeper than :data:`MAX_DEPTH` (PyYAML composes recursively: 20000 nested lists
    were a RecursionError of thousands of lines)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:  # type: ignore[override]
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _LimitError(
                    None,
                    None,
                    f"nested deeper than {MAX_DEPTH} levels",
                    self.peek_event().start_mark,
                )
            return super().compose_node(parent, index)  # pyright: ignore[reportArgumentType]
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:  # type: ignore[override]
        seen: set[object] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # unhashable key: the base constructor reports it
                continue
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping",
                    node.start_mark,
                    f"found duplicate key {key!r}",
                    key_node.start_mark,
                )
        return super().construct_mapping(node, deep=deep)


def _check_expansion(root: yaml.Node) -> None:
    """Reject a document whose aliases expand it past :data:`MAX_NODES` nodes or
    :data:`MAX_DEPTH` levels, or refer to themselves (iterative, memoised per node: an alias
    bomb is measured, never expanded)."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    on_path: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = list(node.value)
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        if done:
            on_path.discard(key)
            size[key] = 1 + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            if size[key] > MAX_NODES or depth[key] > MAX_DEPTH:
                what = f"{MAX_NODES} nodes" if size[key] > MAX_NODES else f"{MAX_DEPTH} levels"
                raise _LimitError(
                    None, None, f"aliases expand the document past {what}", node.start_mark
                )
            continue
        if key in size:
            continue
        if key in on_path:
            raise _LimitError(None, None, "an alias refers to itself", node.start_mark)
        on_path.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in size)


def _compose_checked(text: str) -> object:
    """Parse ``text`` with :class:`_StrictLoader`, checking the limits before constructing."""
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expansion(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def load_yaml(path: str | os.PathLike[str]) -> object:
    """Read one YAML document.

    Args:
        path: The file.

    Returns:
        The parsed document (``None`` for an empty file).

    Raises:
        ConfigError: The file is missing, not a regular file (a FIFO would block), larger than
            :data:`MAX_BYTES`, unreadable or not UTF-8; not valid YAML (the message gives the
            line and column); a mapping gives a key twice; nested deeper than
            :data:`MAX_DEPTH`; or its aliases expand it past :data:`MAX_NODES` nodes.
    """
    name = os.fspath(path)
    file = Path(path)
    try:
        if file.exists() and not file.is_file():  # a folder, a FIFO (reading it blocks), a device
            kind = "a folder" if file.is_dir() else "a FIFO, socket or device"
            raise ConfigError(f"{name}: cannot read: {kind}, not a regular file")
        if file.exists() and file.stat().st_size > MAX_BYTES:
            raise ConfigError(
                f"{name}: {file.stat().st_size} bytes; expected a YAML file of at most {MAX_BYTES}"
            )
        text = file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{name}: no such file") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"{name}: not UTF-8 text (byte {e.start})") from None
    except OSError as e:
        raise ConfigError(f"{name}: cannot read: {e.strerror or one_line(e)}") from None
    try:
        return _compose_checked(text)  # a SafeLoader subclass
    except _LimitError as e:
        mark = e.problem_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(f"{name}: YAML over a limit{at}: {e.problem}") from None
    except RecursionError:  # a limit above should come first; this is the backstop
        raise ConfigError(f"{name}: YAML nested too deeply") from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(e.problem or e.context or "invalid YAML").split())
        what = (
            "invalid YAML"
            if isinstance(e, yaml.constructor.ConstructorError)
            else "YAML syntax error"
        )
        raise ConfigError(f"{name}: {what}{at}: {problem}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{name}: YAML error: {one_line(e)}") from None


def unknown_key_error(key: object, allowed: Iterable[str], where: str) -> ConfigError:
    """A :class:`ConfigError` for ``key``, not one of ``allowed``, in the mapping at ``where``.

    The message suggests the closest allowed key and lists them all.
    """
    allowed = list(allowed)
    listing = ", ".join(allowed) if allowed else "(none)"
    if not isinstance(key, str):
        return ConfigError(
            f"{where}: key {short_repr(key)} is not a string; allowed keys: {listing}"
        )
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return ConfigError(f"{at_key(where, key)}: unknown key{hint} (allowed keys: {listing})")


def check_keys(data: object, allowed: Iterable[str], where: str) -> Mapping[str, object]:
    """Check that ``data`` is a mapping whose keys are all in ``allowed``.

    Args:
        data: The parsed YAML value.
        allowed: The allowed keys.
        where: Location of ``data``, for messages.

    Returns:
        ``data``, typed as a mapping with string keys.

    Raises:
        ConfigError: ``data`` is not a mapping, or has a key not in ``allowed``.
    """
    allowed = list(allowed)
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{where}: expected a mapping with keys {', '.join(allowed)}; got {_kind(data)}"
        )
    for key in data:
        if key not in allowed:
            raise unknown_key_error(key, allowed, where)
    return data  # pyright: ignore[reportUnknownVariableType]


def from_mapping(cls: type[T], data: object, where: str) -> T:
    """Build the frozen dataclass ``cls`` from a parsed YAML mapping.

    Keys are the dataclass's init fields; missing keys take the field defaults. Values are checked
    against the type hints: ``float`` (an int is accepted and converted), ``int`` (not a bool, not
    a float), ``bool``, ``str``, ``Literal[...]``, unions such as ``X | None``, ``tuple[X, ...]``
    (a YAML list) and nested dataclasses (a YAML mapping), recursively.

    Args:
        cls: A dataclass type.
        data: The parsed YAML value.
        where: Location of ``data``, e.g. ``"configs/hardware.yaml: variants[2]"``.

    Returns:
        An instance of ``cls``.

    Raises:
        ConfigError: Not a mapping, an unknown key, a missing required key, a value of the wrong
            type, or a value that ``cls`` rejects (its :class:`SpecError`, prefixed by ``where``).
        TypeError: ``cls`` is not a dataclass or has a type hint this parser does not support (a
            programming error, not a config error).
    """
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise TypeError(f"from_mapping needs a dataclass type, got {cls!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    mapping = check_keys(data, fields, where)
    hints = get_type_hints(cls)
    kwargs: dict[str, object] = {}
    for key, value in mapping.items():
        kwargs[key] = convert(hints[key], value, at_key(where, key))
    missing = [
        name
        for name, f in fields.items()
        if name not in kwargs
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    ]
    if missing:
        raise ConfigError(f"{where}: missing required key(s): {', '.join(missing)}")
    try:
        return cls(**kwargs)
    except SpecError as e:
        raise ConfigError(f"{where}: {one_line(e)}") from None


class _Mismatch(Exception):
    """The value's shape does not match the hint (internal: lets a union try its next arm)."""


def convert(hint: object, value: object, where: str) -> Any:
    """Check ``value`` against the type ``hint`` and convert it (int -> float, list -> tuple).

    Args:
        hint: A type hint supported by :func:`from_mapping`.
        value: The parsed YAML value.
        where: Location of ``value``, for messages.

    Returns:
        The converted value.

    Raises:
        ConfigError: ``value`` does not match ``hint``; the message names ``where``, the value and
            the expected type.
    """
    try:
        return _convert(hint, value, where)
    except _Mismatch:
        raise ConfigError(
            f"{where} = {short_repr(value)} is not allowed; expected {describe(hint)}"
        ) from None


def _convert(hint: object, value: object, where: str) -> Any:
    origin = get_origin(hint)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _Mismatch
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _Mismatch
        return value
    if hint is bool or hint is str:
        if not isinstance(value, hint):  # pyright: ignore[reportArgumentType]
            raise _Mismatch
        return value
    if hint is type(None):
        if value is not None:
            raise _Mismatch
        return None
    if origin is Literal:
        if not any(value == a and type(value) is type(a) for a in get_args(hint)):
            raise _Mismatch
        return value
    if origin is Union or origin is types.UnionType:
        for arm in get_args(hint):
            try:
                return _convert(arm, value, where)
            except _Mismatch:
                continue
        raise _Mismatch
    if origin is tuple:
        args = get_args(hint)
        if len(args) != 2 or args[1] is not Ellipsis:
            raise TypeError(f"{where}: unsupported type hint {hint!r}; use tuple[X, ...]")
        if not isinstance(value, list):
            raise _Mismatch
        return tuple(convert(args[0], item, at_index(where, i)) for i, item in enumerate(value))
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if not isinstance(value, Mapping):
            raise _Mismatch
        return from_mapping(hint, value, where)
    raise TypeError(f"{where}: unsupported type hint {hint!r}")


def describe(hint: object) -> str:
    """Human-readable name of the YAML values a type hint accepts, e.g. ``"a number or null"``."""
    origin = get_origin(hint)
    simple = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}
    if hint is type(None):
        return "null"
    if isinstance(hint, type) and hint in simple:
        return simple[hint]
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(hint))
    if origin is Union or origin is types.UnionType:
        return " or ".join(describe(a) for a in get_args(hint))
    if origin is tuple:
        return f"a list of {describe(get_args(hint)[0])}"
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return f"a mapping ({hint.__name__})"
    return repr(hint)


def _kind(value: object) -> str:
    if value is None:
        return "nothing (null or an empty document)"
    if isinstance(value, list):
        return f"a list {short_repr(value)}"
    return f"{type(value).__name__} {short_repr(value)}"
