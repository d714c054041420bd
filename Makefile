# Two entry points for a fresh machine: `make demo` (the main job) and `make test`.
# Both create the virtual environment on first use; pip's output goes to $(VENV)/install.log.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
LOG := $(VENV)/install.log
EXTRAS ?= rl,ompl,notebooks,dev,cluster

.PHONY: demo test lint bench install

$(STAMP): pyproject.toml
	@echo "[1/4] creating the virtual environment $(VENV)"
	@$(PYTHON) -m venv $(VENV)
	@echo "[2/4] upgrading pip (log: $(LOG))"
	@$(PY) -m pip install --upgrade pip > $(LOG) 2>&1 || { tail -n 30 $(LOG); exit 1; }
	@# torch first, pinned to the CPU build available here; otherwise stable-baselines3 pulls a CUDA build
	@echo "[3/4] installing torch 2.13.0 (CPU)"
	@$(PY) -m pip install torch==2.13.0 >> $(LOG) 2>&1 || { tail -n 30 $(LOG); exit 1; }
	@echo "[4/4] installing redarm-gym with extras [$(EXTRAS)]"
	@$(PY) -m pip install -e ".[$(EXTRAS)]" >> $(LOG) 2>&1 || { tail -n 30 $(LOG); exit 1; }
	@touch $(STAMP)
	@echo "environment ready"

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/redarm demo --out out/demo

test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile

lint: $(STAMP)
	$(VENV)/bin/ruff check .

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do $(PY) $$f; done
