# The course's student kit: make env (once), then make lab.
# Without make: python3 -m venv .venv && .venv/bin/pip install -r requirements.txt quadgait-*.whl
VENV  := .venv
STAMP := $(VENV)/.installed

.PHONY: env lab

env: $(STAMP)

$(STAMP): requirements.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/python -m pip install --disable-pip-version-check -q -r requirements.txt $(wildcard quadgait-*.whl)
	$(VENV)/bin/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# JupyterLab on the assignment notebooks, with this environment's kernel.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab assignments
