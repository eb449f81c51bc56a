"""The book's public repository, set in one place: ``repository.url`` in ``_config.yml``.

With a URL, the book shows a source button and launch buttons for Binder and
Colab (:func:`repository_options`, applied by the book's extension), and
every chapter starts with a hidden cell that installs the package from the
repository where it is missing (on Colab). Without a URL there is none of
them, so that no button leads nowhere. After changing the URL run::

    python book/_ext/repository.py

which writes (or removes) the install cell in every chapter of ``_toc.yml``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
LAUNCH = {"binderhub_url": "https://mybinder.org", "colab_url": "https://colab.research.google.com"}
MARK = "colab-install"
JUPYTER_BOOK_DEFAULT = "https://github.com/executablebooks/jupyter-book"  # the install cell's metadata["quadgait"]


def repository(root: Path = ROOT) -> tuple:
    """``(url, branch)`` of the repository from ``_config.yml`` (``url`` is ``""`` when there is none)."""
    repo = yaml.safe_load((root / "_config.yml").read_text()).get("repository") or {}
    return (repo.get("url") or "").strip(), (repo.get("branch") or "main").strip()


def repository_options(options: dict) -> dict:
    """The theme's options with the source and launch buttons on when there is a repository URL, off when not."""
    out = dict(options or {})
    url = (out.get("repository_url") or "").strip()
    if url == JUPYTER_BOOK_DEFAULT:  # what Jupyter Book fills in when a configuration names no repository
        url = out["repository_url"] = ""
    on = bool(url)
    out["use_repository_button"] = on
    out["use_issues_button"] = False
    out["use_edit_page_button"] = False
    launch = dict(out.get("launch_buttons") or {})
    for key, url in LAUNCH.items():
        launch[key] = url if on else ""
    launch["thebe"] = False
    out["launch_buttons"] = launch
    return out


def install_cell(url: str, branch: str) -> dict:
    """The hidden first cell of a chapter: install quadgait from the repository if Python does not have it."""
    source = (
        "# On Colab (or any Python without quadgait): install the package from the book's repository first.\n"
        "import importlib.util, subprocess, sys\n"
        "\n"
        'if importlib.util.find_spec("quadgait") is None:\n'
        f'    package = "quadgait[derive,figures,maps] @ git+{url}@{branch}"\n'  # what the chapters use
        '    subprocess.run([sys.executable, "-m", "pip", "install", "-q", package], check=True)\n'
    )
    return {
        "cell_type": "code",
        "execution_count": None,
        "id": "colab-install",
        "metadata": {"quadgait": MARK, "tags": ["remove-cell"]},
        "outputs": [],
        "source": source.splitlines(keepends=True),
    }


def sync(notebook: dict, url: str, branch: str = "main") -> dict:
    """``notebook`` with exactly one install cell for ``url`` first, or none when ``url`` is empty."""
    cells = [c for c in notebook["cells"] if c.get("metadata", {}).get("quadgait") != MARK]
    if url:
        cells.insert(0, install_cell(url, branch))
    return {**notebook, "cells": cells}


def chapters(root: Path = ROOT) -> list:
    """The notebooks of the book (those of ``_toc.yml`` that are ``.ipynb`` files)."""
    toc = (root / "_toc.yml").read_text()
    names = [line.split("file:")[1].strip() for line in toc.splitlines() if "file:" in line]
    return [root / f"{n}.ipynb" for n in names if (root / f"{n}.ipynb").exists()]


def main() -> int:
    url, branch = repository()
    for path in chapters():
        nb = json.loads(path.read_text(encoding="utf-8"))
        new = sync(nb, url, branch)
        if new != nb:
            path.write_text(json.dumps(new, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
            print(f"{path.relative_to(ROOT)}: install cell {'written' if url else 'removed'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
