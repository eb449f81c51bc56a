# Table of contents (https://jupyterbook.org/en/stable/structure/toc.html)
format: jb-book
root: book/intro
parts:
  - caption: "Part 1: the method"
    chapters:
      - file: notebooks/01_model
      - file: notebooks/02_derivation
      - file: notebooks/03_stride
      - file: notebooks/04_poincare
      - file: notebooks/05_continuation
  - caption: "Part 2: the gaits"
    chapters:
      - file: notebooks/06_pronking_bounding
      - file: notebooks/07_half_bounding
      - file: notebooks/08_galloping
      - file: notebooks/09_atlas
      - file: notebooks/10_reproducibility
      - file: notebooks/11_assignments
  - caption: "Part 3: beyond the paper"
    chapters:
      - file: notebooks/12_stability_morphology
  - caption: Back matter
    chapters:
      - file: book/references
