"""Every public name re-exported by ladderjax/__init__.py imports and is what it claims."""

from __future__ import annotations

import ast
from pathlib import Path

import ladderjax


def test_every_public_name_imports() -> None:
    tree = ast.parse(Path(ladderjax.__file__).read_text())
    # Eager imports, and the lazy ones declared under ``if TYPE_CHECKING:`` (module __getattr__).
    body = [*tree.body, *(n for s in tree.body if isinstance(s, ast.If) for n in s.body)]
    names = [
        alias.asname
        for node in body
        if isinstance(node, ast.ImportFrom) and node.level == 1
        for alias in node.names
    ]
    assert len(names) > 20
    for name in names:
        assert name is not None and not name.startswith("_")
        obj = getattr(ladderjax, name)
        assert getattr(obj, "__name__", name) == name, name
