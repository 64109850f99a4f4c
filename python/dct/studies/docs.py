"""The blocks of the docs that the studies write (`dct study ... --update-docs`): the text between
`<!-- <tag>:begin -->` and `<!-- <tag>:end -->` in a Markdown file is replaced by a study's
table, so that what the docs show is what the study computed."""

from __future__ import annotations

import pathlib
import re

from ..system.definition import REPO

VALIDATION = REPO / "docs" / "VALIDATION.md"
SWEEPS = REPO / "docs" / "SWEEPS.md"


def write_block(path: pathlib.Path, tag: str, text: str) -> None:
    """Replace the block `tag` of `path` by `text` (which ends with a newline)."""
    doc = path.read_text(encoding="utf-8")
    begin, end = (re.escape(f"<!-- {tag}:{m} -->") for m in ("begin", "end"))
    pattern = re.compile(rf"({begin}\n).*?({end})", re.S)
    if not pattern.search(doc):
        raise ValueError(f"{path}: no <!-- {tag}:begin --> ... <!-- {tag}:end --> block")
    path.write_text(pattern.sub(lambda m: m.group(1) + text + m.group(2), doc), encoding="utf-8")
