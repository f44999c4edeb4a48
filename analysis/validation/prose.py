"""The report's prose: ``string.Template`` blocks read from ``templates/<name>.md``.

A template file holds named blocks. A line ``[block_name]`` starts a block, and text before the
first block is a comment for the reader. In a block, the lines of a paragraph are joined with
single spaces into one markdown line (so the files can be wrapped freely), paragraphs are
separated by one blank line, and leading and trailing blank lines are dropped. ``$name`` or
``${name}`` is replaced by the value passed to :func:`render` (every placeholder must be given;
``$$`` is a literal dollar sign). The files ship with the package
(``[tool.setuptools.package-data]`` in pyproject.toml) and are read with :mod:`importlib.resources`,
so they are found in an editable install and in a wheel alike.
"""

from __future__ import annotations

import functools
import re
from importlib import resources
from string import Template

__all__ = ["render", "blocks"]

_BLOCK = re.compile(r"^\[([a-z0-9_]+)\]$")


@functools.cache
def blocks(name: str) -> dict[str, Template]:
    """Return the blocks of ``templates/<name>.md`` by block name."""
    text = resources.files(__package__).joinpath("templates", f"{name}.md").read_text("utf-8")
    found: dict[str, list[str]] = {}
    current = None
    for line in text.splitlines():
        match = _BLOCK.match(line)
        if match:
            current = found.setdefault(match.group(1), [])
        elif current is not None:
            current.append(line.rstrip())
    return {block: Template(_paragraphs(lines)) for block, lines in found.items()}


def _paragraphs(lines: list[str]) -> str:
    paragraphs, current = [], []
    for line in [*lines, ""]:
        if line:
            current.append(line)
        elif current:
            paragraphs.append(" ".join(current))
            current = []
    return "\n\n".join(paragraphs)


def render(template: str, block: str, /, **values) -> str:
    """Return block ``block`` of ``templates/<template>.md`` with its placeholders filled."""
    return blocks(template)[block].substitute(values)
