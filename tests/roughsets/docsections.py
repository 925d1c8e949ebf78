"""Reading docs/roughsets.md in the tests that check it: a section by its title, the rows of a
table after a heading."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "roughsets.md"


def section(title: str) -> str:
    """The section of docs/roughsets.md that starts at ``title``, up to the next ``## ``."""
    text = DOC.read_text(encoding="utf-8")
    start = text.index(title)
    end = text.find("\n## ", start + len(title))
    return text[start:] if end < 0 else text[start:end]


def rows(text: str, heading: str) -> dict[str, str]:
    """First column (a `name`) -> second column of the table after ``heading`` in ``text``."""
    part = text[text.index(heading):]
    out = {}
    for line in part.splitlines()[1:]:
        m = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if m:
            out[m.group(1)] = m.group(2).strip()
        elif out and not line.startswith("|"):
            break
    return out
