# Jupyter Book 1 configuration (https://jupyterbook.org/en/stable/customize/config.html)
title: "quadgait: the gaits of a spring-loaded quadruped"
author: The quadgait authors
copyright: "2026, the quadgait authors"
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .pytest_cache
  - .ruff_cache
  - _build
  - "**/.ipynb_checkpoints"
  - benchmarks
  - tests
  - src
  - README.md
  - CHANGELOG.md
  - LICENSE-BOOK.md
  - book/_ext

execute:
  # Always re-execute: a cache would not notice changes in src/.
  execute_notebooks: force
  timeout: 900
  allow_errors: false

bibtex_bibfiles:
  - book/references.bib

# The project's public repository, in this one place. With a URL the book shows a source button and
# launch buttons (Binder, Colab), and `python book/_ext/repository.py` puts a hidden install cell for Colab
# into every chapter; without one (now: there is no public repository yet) there is none of them, so that
# no button leads nowhere (book/_ext/repository.py).
repository:
  url: ""
  branch: main

launch_buttons:
  notebook_interface: classic

html:
  use_download_button: true

sphinx:
  local_extensions:
    quadgait_refs: book/_ext  # short public names (quadgait.simulate) resolve to where they are documented
    editions: book/_ext  # the reader's edition (this one) without the exercises' solutions (book/_ext/editions.py)
  extra_extensions:
    - sphinx-mathjax-offline  # MathJax 3 shipped with the book: no CDN, renders offline
    - sphinx_exercise
    - sphinx.ext.autodoc  # the API reference, from the docstrings
    - sphinx.ext.napoleon  # numpydoc sections
    - sphinxarg.ext  # the command-line reference, from the argparse parser
  config:
    autodoc_typehints: none  # the docstrings say what the types are
    autodoc_member_order: bysource
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_param: false  # parameter types as text, not cross-references to NumPy's docs (offline build)
    napoleon_use_rtype: false
    napoleon_use_ivar: true  # "Attributes" as fields: no second description of a dataclass field
    add_module_names: false
    bibtex_reference_style: author_year
    bibtex_default_style: quadgait  # reference list labelled by author and year (book/_ext/quadgait_refs.py)
    nb_execution_raise_on_error: true
    # "reader": the book everybody reads (and students get); `make course` builds the "instructor" edition.
    quadgait_edition: reader
    # Markdown printed by a cell (the tables) is parsed as MyST, which has tables; plain CommonMark has none.
    nb_render_markdown_format: myst
    html_show_copyright: true
    html_context:
      default_mode: light  # the theme's mode switch starts from light (an empty mode logs a console error)
