# quadgait: make book | make pdf | make test | make test-fast | make course | make lab | make serve | make bench
#           make map | make codegen | make lint | make env | make clean
# Every target but serve and clean sets up .venv first (python3 -m venv + the exact pins in requirements.txt).

VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
JOBS   ?= 2

.PHONY: env book pdf test test-fast course lab serve bench codegen lint clean map curves golden

env: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# The HTML book in _build/html, the reader's edition: the course chapter shows each assignment's text, starting cells
# and public tests, and no chapter shows its exercises' solutions (book/_ext/editions.py); it is also the students'
# (make course copies it). Warnings are errors; a failing cell's report is in _build/html/reports/. A figure that the
# book's check finds unreadable on a phone or with a label over its data fails its cell (QUADGAIT_FIGURE_CHECKS=error,
# quadgait.figures.display).
book: $(STAMP)
	QUADGAIT_FIGURE_CHECKS=error $(VENV)/bin/jupyter-book build . -W -n --keep-going

# The body map shipped with the book (book/data/body_map.zarr, read by chapter 14): MAP_GRID, 13 x 13 = 169 bodies
# over (lb, kr); its last measured time (`time make map`) is in benchmarks/RESULTS.md and on the book's Performance
# page. The sweep's own store in _build/maps resumes if interrupted; the shipped copy
# (one chunk per variable) is written only when the sweep is complete. `pytest -m shipped` checks it.
MAP_GRID := --lb 0.35:0.65:13 --kr 0.5:2:13
map: $(STAMP)
	$(PY) -m quadgait sweep $(MAP_GRID) --out _build/maps/body_map.zarr --jobs $(JOBS)
	$(PY) -c "import quadgait as qg, quadgait.maps.store as m; m.save_map(qg.open_map('_build/maps/body_map.zarr'), 'book/data/body_map.zarr')"

# The bifurcation curves shipped with the book (book/data/curves_*.npz, read by chapter 16): every special point of
# the default atlas followed in lb at kr = 1 and along the balanced line, in kr at lb = 0.5, and in J, k and omega2 (a few minutes
# with JOBS=2; benchmarks/RESULTS.md). Each file is written atomically; `pytest -m shipped` checks them.
CURVES_DATA := book/data
curves: $(STAMP)
	$(PY) -m quadgait curves --parameter lb --range 0.35:0.65 --out $(CURVES_DATA)/curves_lb.npz --jobs $(JOBS)
	$(PY) -m quadgait curves --parameter lb --balanced --range 0.35:0.65 --out $(CURVES_DATA)/curves_lb_balanced.npz --jobs $(JOBS)
	$(PY) -m quadgait curves --parameter kr --range 0.5:2 --out $(CURVES_DATA)/curves_kr.npz --jobs $(JOBS)
	$(PY) -m quadgait curves --parameter J --range 1.5:2.5 --out $(CURVES_DATA)/curves_J.npz --jobs $(JOBS)
	$(PY) -m quadgait curves --parameter k --range 8:12 --out $(CURVES_DATA)/curves_k.npz --jobs $(JOBS)
	$(PY) -m quadgait curves --parameter omega2 --range 15:25 --out $(CURVES_DATA)/curves_omega2.npz --jobs $(JOBS)

# The golden atlas (tests/data/golden_atlas.json), a fingerprint of the default atlas that tests/test_golden.py holds
# quadgait._version.ALGORITHM to. Write it again only with a bump of ALGORITHM, in a change meant to alter values.
golden: $(STAMP)
	$(PY) tests/golden.py --write

# The whole book as one PDF in _build/pdf/quadgait.pdf, printed by headless Chromium from the HTML book
# (no TeX): math typeset by the shipped MathJax, animations as strips of frames, a table of contents and
# PDF bookmarks. Runs `make book` first if there is no HTML book.
pdf: $(STAMP)
	@test -f _build/html/index.html || $(MAKE) book
	$(PY) book/_ext/pdf.py --html _build/html --out _build/pdf/quadgait.pdf

# The longest chapters start first (chapter 12 alone is about half of one process's share), then the other
# chapters, then the unit tests, which fill in around them so that neither process idles at the end. Files are
# named one by one (a folder would be collected in its own order) and xdist keeps that order
# (--no-loadscope-reorder; by default it would start the files with the most tests first, the chapters last).
NB_FIRST  := notebooks/12_stability_morphology.ipynb notebooks/10_reproducibility.ipynb notebooks/02_derivation.ipynb
NOTEBOOKS := $(NB_FIRST) $(filter-out $(NB_FIRST),$(sort $(wildcard notebooks/*.ipynb)))

# The test suite: unit tests, doctests of the package, and every notebook under nbmake, on $(JOBS) processes,
# a file at a time (so that a file's tests share what they compute); they share the run's own atlas cache
# (conftest.py). The tests marked `slow` run too. Left out: the checks of the built course (`course`), the
# recomputation of the shipped map (`shipped`) and the wheel installed outside the repository (`wheel`,
# tests/test_wheel.py); the checks of the built book (`book`) skip, with the reason, when there is no book.
# .ci/run runs them all. Tests the machine cannot run (no sandbox for grading, no Chromium, another SymPy than
# _generated.py's, root or not root) skip with their reason. As in make book, a chapter's figure that fails the
# book's figure check fails its cell (QUADGAIT_FIGURE_CHECKS=error).
test: $(STAMP)
	QUADGAIT_FIGURE_CHECKS=error $(PY) -m pytest -n $(JOBS) --dist loadfile --no-loadscope-reorder -m "not course and not shipped and not wheel" --nbmake $(NOTEBOOKS) tests src/quadgait

# Unit tests only, without the notebooks and the tests marked slow.
test-fast: $(STAMP)
	$(PY) -m pytest -n $(JOBS) --dist loadfile -m "not slow and not course and not wheel" tests src/quadgait

# The course in _build/course, from course/assignments/: the instructor's edition of the book (instructor/html, with
# every solution, hidden test and rubric, the chapters' exercise solutions and the teacher's guide), built from the
# chapters `make book` executed (which runs first if they are missing); the student kit (student/: the notebooks, and
# html, a copy of the reader's book _build/html); solutions and autograder. The build grades every solution in its
# sandbox (bubblewrap) and fails if one is not full marks or if a book students get prints a hidden answer or a
# solution's line.
# With PERSONAL=roster.csv, each student of the roster then gets notebooks of their own body (_build/course/personal).
course: $(STAMP)
	@test -d _build/jupyter_execute/notebooks -a -f _build/html/index.html || $(MAKE) book
	$(PY) course/build.py
	$(if $(PERSONAL),$(PY) course/build.py --personal $(PERSONAL))

# JupyterLab on the chapters, with the project's kernel (.venv).
lab: $(STAMP)
	$(VENV)/bin/jupyter lab notebooks

# The built book on http://localhost:8000 (search snippets need it: browsers block fetch() under file://).
serve:
	@test -f _build/html/index.html || { echo "no book in _build/html: run make book first"; exit 2; }
	python3 -m http.server --directory _build/html --bind 127.0.0.1 8000

bench: $(STAMP)
	$(PY) benchmarks/bench_stride.py --write
	$(PY) benchmarks/bench_atlas.py --write
	$(PY) benchmarks/bench_stability.py --write
	$(PY) benchmarks/bench_maps.py --write
	$(PY) benchmarks/bench_curves.py --write
	$(PY) benchmarks/bench_grading.py --write  # grading a class: after `make course` (skipped before)

codegen: $(STAMP)
	$(PY) -m quadgait.model.codegen

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks
	$(VENV)/bin/ruff check course/build.py course/references.py course/autograder.py course/leaks.py book/_ext
	$(VENV)/bin/codespell src tests benchmarks book course README.md

clean:
	rm -rf _build .pytest_cache .ruff_cache
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -print -exec rm -rf {} +
