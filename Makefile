# ROAD: two commands on a fresh machine — `make demo` and `make test`. Both (re)build .venv
# from the pinned requirements first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.road-installed

.PHONY: venv demo test bench lock clean-venv

$(STAMP): requirements.txt requirements.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade "pip==26.3"
	$(BIN)/python -m pip install -q -r requirements.txt -c requirements.lock
	$(BIN)/python -m pip install -q --no-deps --no-build-isolation -e .
	touch $(STAMP)

venv: $(STAMP)

demo: venv
	$(BIN)/road kg load
	$(BIN)/road demo

test: venv
	$(BIN)/road kg validate
	$(BIN)/python -m pytest -q

bench: venv
	$(BIN)/road bench sim --scenario intersection --steps 300
	$(BIN)/road bench sim --scenario roundabout --steps 300

# Re-resolve the full pinned set after changing requirements.txt.
lock: venv
	$(BIN)/python -m pip freeze --exclude-editable | grep -v '^road==' > requirements.lock

clean-venv:
	rm -rf $(VENV)
