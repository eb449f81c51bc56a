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

html:
  use_repository_button: false

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline  # MathJax 3 shipped with the book: no CDN, renders offline
    - sphinx_exercise
  config:
    bibtex_reference_style: author_year
    nb_execution_raise_on_error: true
    html_show_copyright: true
