"""Sphinx extension of the book: references to the package resolved the way readers write them.

- ``quadgait.simulate`` (a name the package re-exports at its top) resolves
  to where it is documented, ``quadgait.stride.trajectory.simulate``; likewise
  ``quadgait.Atlas.point``, and ``simulate`` in the package's own docstring.
  The chapters and docstrings can use the short public names, and every object is documented once, on its module's page.
- The reference list labels its entries by author and year ("Allgower and
  Georg 1990"), as the text cites them, instead of pybtex's alpha labels
  ("AG90"): the style ``quadgait`` (``bibtex_default_style`` in
  ``_config.yml``).
- Thebe (live code cells from a Jupyter server) is off in this book, but
  Jupyter Book loads its scripts anyway, twice: a JavaScript error on every
  page ("THEBE_JS_URL has already been declared") and a link to unpkg.com.
  They are taken out of every page, and so is the configuration sphinx-thebe
  writes into each page: with none given, it names a repository of
  somebody else's (``binder-examples/jupyter-stacks-datascience``).
- With a repository URL in ``_config.yml`` the build has the tag
  ``repository``, so that a page can say what the launch buttons do only
  when there are some (``{only} repository``).
- The types in numpydoc sections (``ndarray, shape (n, 22)``, ``int``) are
  prose: the words that are not names of the package (lower-case words,
  numbers, ``ndarray``, one-letter matrix names) are shown as text instead
  of failing as references. Every other missing reference still fails the
  build (``-n``).
"""

import importlib
import pkgutil
import re
import sys
from pathlib import Path

_PROSE = re.compile(r"^(?:[a-z_][a-z_0-9]*|\d+|ndarray|[A-Z])$")


def _module_prefix(parts):
    """The longest leading part of ``parts`` that imports as a module, and the module."""
    for i in range(len(parts), 0, -1):
        try:
            return i, importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
    return 0, None


def _defining_module(owner, name, value):
    """Where ``value``, the attribute ``name`` of module ``owner``, is documented: its own module, or for data
    (which carry no ``__module__``) the module of the package that assigns it."""
    module = getattr(value, "__module__", None)
    if isinstance(module, str) and module.startswith("quadgait"):
        return module
    if owner.__name__ == "quadgait" and name in owner._EXPORTS:  # a name re-exported at the top
        return f"quadgait.{owner._EXPORTS[name]}"
    # a subpackage re-exporting a module's data: the module that lists it in its __all__
    for sub in pkgutil.iter_modules(getattr(owner, "__path__", [])):
        candidate = importlib.import_module(f"{owner.__name__}.{sub.name}")
        if getattr(candidate, name, None) is value and name in getattr(candidate, "__all__", ()):
            return candidate.__name__
    return owner.__name__


def _canonical(target: str):
    """``target`` as documented: a module under its own name (``quadgait.stability`` is
    ``quadgait.analysis.stability``), a re-exported name in the module that defines it (``quadgait.simulate``
    is ``quadgait.stride.trajectory.simulate``, ``quadgait.engine.continuation`` is
    ``quadgait.engine.core.continuation``); ``None`` if that is ``target`` itself or nothing."""
    parts = target.split(".")
    if len(parts) < 2 or parts[0] != "quadgait":
        return None
    i, owner = _module_prefix(parts)
    if owner is None:
        return None
    if i == len(parts):
        name = owner.__name__
    else:
        value = getattr(owner, parts[i], None)
        if value is None:
            return None
        name = ".".join([_defining_module(owner, parts[i], value), *parts[i:]])
    return name if name != target else None


def _missing(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"]
    if "." not in target and node.get("py:module") == "quadgait":  # a short name in the package's own docstring
        target = f"quadgait.{target}"
    canonical = _canonical(target)
    if canonical is not None:
        domain = env.get_domain("py")
        node = node.deepcopy()
        node["reftarget"] = canonical
        return domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], canonical, node, contnode)
    if node.get("reftype") in ("class", "obj") and _PROSE.match(target):
        return contnode
    return None


def _author_year_style():
    from pybtex.style.formatting.unsrt import Style as Unsrt  # start-up: pybtex is loaded with the bibliography
    from pybtex.style.labels import BaseLabelStyle

    class AuthorYearLabels(BaseLabelStyle):
        def format_labels(self, sorted_entries):
            for entry in sorted_entries:
                people = entry.persons.get("author") or entry.persons.get("editor") or []
                names = [" ".join(p.last_names).replace("{", "").replace("}", "") for p in people] or ["Anon."]
                who = names[0] if len(names) == 1 else " and ".join(names) if len(names) == 2 else names[0] + " et al."
                yield f"{who} {entry.fields.get('year', 'n.d.')}"

    class AuthorYear(Unsrt):
        default_label_style = AuthorYearLabels
        default_sorting_style = "author_year_title"

    return AuthorYear


def _drop_thebe(app, pagename, templatename, context, doctree):
    def thebe(asset):
        body = getattr(asset, "attributes", {}).get("body") or ""
        return "thebe" in str(getattr(asset, "filename", asset) or "") or "THEBE_JS_URL" in body

    for key in ("script_files", "css_files"):
        if key in context:
            context[key] = [a for a in context[key] if not thebe(a)]


def _drop_thebe_config(app, doctree, docname):
    # sphinx-thebe's per-page configuration (binder options and kernel name): thebe is off, nothing reads it
    from docutils import nodes  # start-up: docutils is loaded with Sphinx

    for node in list(doctree.findall(nodes.raw)):
        if "x-thebe-config" in node.astext() or node.astext().startswith("<script>kernelName"):
            node.parent.remove(node)


def _repository_buttons(app, config):
    # source and launch buttons only when _config.yml names a repository (book/_ext/repository.py)
    sys.path.insert(0, str(Path(__file__).parent))
    from repository import repository_options  # start-up: only the book build needs it

    config.html_theme_options = repository_options(config.html_theme_options)
    if config.html_theme_options.get("repository_url"):
        app.tags.add("repository")


def _add_static(app):
    # the book's own style sheet (book/_ext/static/quadgait.css): phone-sized figures, print rules
    app.config.html_static_path.append(str(Path(__file__).parent / "static"))
    app.add_css_file("quadgait.css")


def setup(app):
    from pybtex.plugin import register_plugin  # start-up: only the book build needs it

    register_plugin("pybtex.style.formatting", "quadgait", _author_year_style())
    app.connect("missing-reference", _missing)
    app.connect("html-page-context", _drop_thebe)
    app.connect("doctree-resolved", _drop_thebe_config, priority=900)  # after sphinx-thebe's own (500)
    app.connect("builder-inited", _add_static)
    app.connect("config-inited", _repository_buttons)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
