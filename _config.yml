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

execute:
  # Always re-execute: a cache would not notice changes in src/.
  execute_notebooks: force
  timeout: 900
  allow_errors: false

bibtex_bibfiles:
  - book/references.bib

repository:
  # Set to the public repository when there is one: the launch buttons point there.
  url: https://github.com/quadgait/quadgait
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: classic
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com
  thebe: false

html:
  use_repository_button: false
  use_download_button: true

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline  # MathJax 3 shipped with the book: no CDN, renders offline
    - sphinx_exercise
  config:
    bibtex_reference_style: author_year
    nb_execution_raise_on_error: true
    # Markdown printed by a cell (the tables) is parsed as MyST, which has tables; plain CommonMark has none.
    nb_render_markdown_format: myst
    html_show_copyright: true
