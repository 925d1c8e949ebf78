"""Reading the docs in the tests that check them: a section by its title, the rows of a table
after a heading."""

import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def section(doc: Path, title: str) -> str:
    """The section of ``doc`` that starts at ``title``, up to the next ``## ``."""
    text = doc.read_text(encoding="utf-8")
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
