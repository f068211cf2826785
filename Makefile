# Set-up-and-go targets.  Each creates the virtual environment when it is missing.
#   make run    – the main job
#   make test   – the test suite
PYTHON ?= $(shell pyenv which python 2>/dev/null || command -v python3.12 || command -v python3)
VENV   := .venv
STAMP  := $(VENV)/.installed

.PHONY: run test venv bench clean-venv

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 12), "softdrop needs Python >= 3.12 (pyenv: see .python-version)"'
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[workflow,test]'
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/snakemake --profile workflow/profiles/default
	$(VENV)/bin/snakemake --profile workflow/profiles/default --report results/report.html
	@echo "datasets: $$(ls results/*/*.nc | tr '\n' ' ')"
	@echo "figures:  results/<study>/figures/*.png; report: results/report.html"

test: $(STAMP)
	$(VENV)/bin/python -m pytest

bench: $(STAMP)
	$(VENV)/bin/python benchmarks/reference_case.py

clean-venv:
	rm -rf $(VENV)
