# Conda environment (conda-forge) for Binder and conda users; the pip pins are the project's exact pins.
name: quadgait
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip=24.0
  - pip:
      - -r requirements.txt
      - -e .
