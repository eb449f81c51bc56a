# The course's student kit: make env (once), then make lab. PYTHON is a Python 3.11 (make env PYTHON=python3).
# Without make: python3.11 -m venv .venv && .venv/bin/python -m pip install --no-deps -r requirements.txt quadgait-*.whl
PYTHON ?= python3.11
VENV   := .venv
STAMP  := $(VENV)/.installed

.PHONY: env lab

env: $(STAMP)

# --no-deps: requirements.txt lists every package the notebooks need, at its version
$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --disable-pip-version-check -q --no-deps -r requirements.txt $(wildcard quadgait-*.whl)
	$(VENV)/bin/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# JupyterLab on the assignment notebooks, with this environment's kernel.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab assignments
