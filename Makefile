# Two set-up commands: `make validate` and `make test`. Each creates .venv when it is
# missing and installs the package with its test and optional extras (cluster, export); the install is skipped while
# pyproject.toml is unchanged (the stamp file records the last install).
PYTHON ?= python3.11
VENV := .venv
STAMP := $(VENV)/.installed
BIN := $(VENV)/bin
REPORT_DIR ?= results/validation
# cases at a time in `make validate` (2 cores: 127 s wall against about 200 s one at a time)
VALIDATE_JOBS ?= 2

.PHONY: test validate docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,cluster,export]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

validate: $(STAMP)
	$(BIN)/fsikit validate --quick --jobs $(VALIDATE_JOBS) --out $(REPORT_DIR)

# The documentation site (MkDocs, from docs/) into results/site; warnings are errors.
DOCS_STAMP := $(VENV)/.docs-installed

$(DOCS_STAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,cluster,export,docs]'
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(BIN)/mkdocs build --strict --quiet
	@echo "documentation site: results/site/index.html"

clean:
	rm -rf $(VENV) results
