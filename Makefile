# Two commands on a fresh machine:  `make run` (the demo)  and  `make test` (the test suite).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test install schemas bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

## run the bundled demo on the embedded default (one process, no router, no mic, no network)
run: $(STAMP)
	$(BIN)/vta run --fast --report out/demo-report.json

## the whole test suite
test: $(STAMP)
	$(BIN)/python -m pytest -q -p no:cacheprovider tests

schemas: $(STAMP)
	$(BIN)/vta schemas --write

bench: $(STAMP)
	$(BIN)/python benchmarks/latency.py
	$(BIN)/python benchmarks/parse.py
	$(BIN)/python benchmarks/sim.py

clean:
	rm -rf $(VENV) out
