"""The chapters are stored without outputs (make test executes them under nbmake)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))


def test_there_are_chapters():
    assert NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_without_outputs(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{path.name}: strip the outputs before committing"
            assert cell.get("execution_count") is None, f"{path.name}: strip the execution counts"
    assert nb["metadata"]["kernelspec"]["name"] == "python3"


def _repository_module():
    import importlib.util as iu

    spec = iu.spec_from_file_location("book_repository", Path(__file__).parents[1] / "book" / "_ext" / "repository.py")
    mod = iu.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_repository_is_set_in_one_place():
    # _config.yml's repository.url decides the buttons and the Colab install cell of every chapter
    repo = _repository_module()
    url, branch = repo.repository()
    chapters = repo.chapters()
    assert len(chapters) >= 11
    for path in chapters:
        nb = json.loads(path.read_text(encoding="utf-8"))
        assert repo.sync(nb, url, branch) == nb, f"{path.name}: run python book/_ext/repository.py"
    for unset in ("", repo.JUPYTER_BOOK_DEFAULT):  # Jupyter Book's default when no repository is named
        off = repo.repository_options({"repository_url": unset})
        assert not off["use_repository_button"] and not off["launch_buttons"]["colab_url"]
    on = repo.repository_options({"repository_url": "https://example.org/quadgait"})
    assert on["use_repository_button"] and on["launch_buttons"]["binderhub_url"] == "https://mybinder.org"
    # with a URL every chapter gets exactly one hidden install cell, first; without, it goes again
    nb = json.loads(chapters[0].read_text(encoding="utf-8"))
    with_cell = repo.sync(repo.sync(nb, "https://example.org/quadgait"), "https://example.org/quadgait")
    first = with_cell["cells"][0]
    assert sum(c["metadata"].get("quadgait") == repo.MARK for c in with_cell["cells"]) == 1
    assert "git+https://example.org/quadgait@main" in "".join(first["source"])
    assert "remove-cell" in first["metadata"]["tags"]
    assert repo.sync(with_cell, "") == nb


def test_the_binder_environment_uses_the_pins():
    # Binder builds environment.yml: the project's exact pins for the interpreter they were resolved for
    import yaml

    root = Path(__file__).parents[1]
    env = yaml.safe_load((root / "environment.yml").read_text())
    deps = env["dependencies"]
    python = next(d for d in deps if isinstance(d, str) and d.startswith("python="))
    assert python == f"python={sys.version_info.major}.{sys.version_info.minor}"
    pip = next(d["pip"] for d in deps if isinstance(d, dict))
    assert pip == ["-r requirements.txt", "-e ."]
    pins = [line for line in (root / "requirements.txt").read_text().splitlines() if line and not line.startswith("#")]
    assert pins and all("==" in line for line in pins), "requirements.txt pins every package exactly"
    out = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout


def test_the_python_versions_allowed_are_the_ones_tested():
    # requires-python allows the interpreter the pins were resolved for (environment.yml), which these tests run on
    # (above), and no other: a version it allows but nobody tests (3.12 once) fails the binder test above
    import tomllib

    import yaml
    from packaging.specifiers import SpecifierSet

    root = Path(__file__).parents[1]
    spec = SpecifierSet(tomllib.loads((root / "pyproject.toml").read_text())["project"]["requires-python"])
    env = yaml.safe_load((root / "environment.yml").read_text())
    pinned = next(d for d in env["dependencies"] if isinstance(d, str) and d.startswith("python="))
    allowed = [f"3.{minor}" for minor in range(100) if f"3.{minor}" in spec]
    assert allowed == [pinned.removeprefix("python=")], (str(spec), pinned)
    assert f"{sys.version_info.major}.{sys.version_info.minor}" in allowed


def _captions():
    """``(chapter, figure name, caption)`` of every figure caption of the chapters (MyST-NB cell metadata)."""
    out = []
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            fig = cell.get("metadata", {}).get("mystnb", {}).get("figure", {})
            if fig.get("caption"):
                out.append((path.name, fig.get("name", "?"), fig["caption"]))
    return out


def _clauses(text):
    """A caption's clauses (split at sentence ends, semicolons and colons), as lower-case word tuples."""
    import re

    parts = re.split(r"[.;:](?:\s|$)", text)
    return [tuple(re.findall(r"[a-z0-9]+", p.lower())) for p in parts]


def test_no_caption_repeats_another():
    """One explanation per convention: a clause of more than eight words appears in one caption only (a pointer to
    the figure that explains, "as in {numref}`...`", is not a repetition).

    The gait sheets' captions once each repeated the whole explanation of how a sheet is drawn (issue 29)."""
    seen, repeated = {}, []
    for chapter, name, caption in _captions():
        for clause in _clauses(caption):
            pointer = any(clause[i : i + 3] == ("as", "in", "numref") for i in range(len(clause)))
            if len(clause) <= 8 or pointer:
                continue
            if clause in seen and seen[clause] != name:
                repeated.append(f"{chapter} {name} repeats {seen[clause]}: {' '.join(clause)}")
            seen.setdefault(clause, name)
    assert len(_captions()) > 40 and repeated == []
