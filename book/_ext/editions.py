"""Sphinx extension of the book: the reader's edition and the instructor's, from the same sources.

``quadgait_edition`` (in ``_config.yml``, under ``sphinx.config``) is
``"reader"`` for the book ``make book`` builds, the one everybody reads and
students get, and ``"instructor"`` for the edition ``make course`` builds in
``_build/course/instructor/html``. In the reader's edition every chapter
exercise's worked solution (the cells from ``{solution-start}`` to
``{solution-end}``) is absent: taken out of the pages (and so of the search
index) after sphinx-exercise has gathered it, and out of the page sources
offered for download (``_sources/``) once they are written. The chapters
are still executed whole, solutions included, so that the instructor's
edition reuses them as they are. The edition is also a tag of the build,
so that a page can hold text for one edition only (``{only} reader``).

The course pages of each edition are written by ``course/build.py``: the
reader's are committed in ``book/course/``, the instructor's are made only
in the instructor's build.
"""

from __future__ import annotations

import json
from pathlib import Path

EDITIONS = ("reader", "instructor")


def _starts(cell, marker: str) -> bool:
    source = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
    return cell["cell_type"] == "markdown" and source.lstrip().startswith("```{" + marker + "}")


def strip_solutions(nb) -> int:
    """Remove every chapter exercise's solution (the cells from ``{solution-start}`` to ``{solution-end}``) from
    the notebook ``nb`` (a dictionary or an nbformat notebook); the number of cells removed."""
    keep, inside, removed = [], False, 0
    for c in nb["cells"]:
        inside = inside or _starts(c, "solution-start")
        if inside:
            removed += 1
            inside = not _starts(c, "solution-end")
            continue
        keep.append(c)
    if inside:
        raise ValueError("a {solution-start} without its {solution-end}")
    nb["cells"] = keep
    return removed


def _edition(app) -> str:
    edition = app.config.quadgait_edition
    if edition not in EDITIONS:
        raise ValueError(f"quadgait_edition is {edition!r}; it must be one of {', '.join(EDITIONS)}")
    return edition


def _transform():
    from sphinx.transforms import SphinxTransform  # start-up: the classes exist only once Sphinx runs
    from sphinx_exercise.nodes import solution_node  # start-up: as above

    class DropSolutions(SphinxTransform):
        """In the reader's edition, take out each solution sphinx-exercise has just merged (priority 10)."""

        default_priority = 11

        def apply(self):
            if _edition(self.app) == "reader":
                for node in list(self.document.findall(solution_node)):
                    node.parent.remove(node)

    return DropSolutions


def _strip_sources(app, exception) -> None:
    """In the reader's edition, the notebooks offered for download without their exercises' solutions."""
    if exception is not None or _edition(app) != "reader" or app.builder.format != "html":
        return
    for path in sorted((Path(app.outdir) / "_sources").rglob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        if strip_solutions(nb):
            path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


def _tag(app, config) -> None:
    # the edition is also a tag: a page can say what only one edition holds ({only} reader, {only} instructor)
    app.tags.add(_edition(app))


def setup(app):
    app.add_config_value("quadgait_edition", "reader", "env", [str])
    app.connect("config-inited", _tag)
    app.add_transform(_transform())
    app.connect("build-finished", _strip_sources)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
