# Table of contents (https://jupyterbook.org/en/stable/structure/toc.html)
format: jb-book
root: book/intro
parts:
  - caption: "Part 1: the method"
    numbered: true
    chapters:
      - file: notebooks/01_model
      - file: notebooks/02_derivation
      - file: notebooks/03_stride
      - file: notebooks/04_poincare
      - file: notebooks/05_continuation
  - caption: "Part 2: the gaits"
    numbered: true
    chapters:
      - file: notebooks/06_pronking_bounding
      - file: notebooks/07_half_bounding
      - file: notebooks/08_galloping
      - file: notebooks/09_atlas
      - file: notebooks/10_reproducibility
      - file: book/course/index
        sections:
          - file: book/course/a01-model
          - file: book/course/a02-derivation
          - file: book/course/a03-stride
          - file: book/course/a04-poincare
          - file: book/course/a05-continuation
          - file: book/course/a06-pronking-bounding
          - file: book/course/a07-half-bounding
          - file: book/course/a08-galloping
          - file: book/course/a09-atlas
          - file: book/course/a10-reproducibility
          - file: book/course/a11-stability
          - file: book/course/a12-morphology
  - caption: "Part 3: beyond the paper"
    numbered: true
    chapters:
      - file: notebooks/12_stability_morphology
      - file: notebooks/13_complete_atlas
      - file: notebooks/14_body_map
      - file: notebooks/15_period_two
      - file: notebooks/16_curves
  - caption: "Reference"
    chapters:
      - file: book/conventions
      - file: book/paper
      - file: book/glossary
      - file: book/package
      - file: book/api/index
        sections:
          - file: book/api/quadgait
          - file: book/api/model
          - file: book/api/engine
          - file: book/api/stride
          - file: book/api/gaits
          - file: book/api/analysis
          - file: book/api/atlas
          - file: book/api/maps
          - file: book/api/figures
          - file: book/api/course
          - file: book/api/cli
      - file: book/cli
      - file: book/limits
      - file: book/performance
  - caption: Back matter
    chapters:
      - file: book/references
