# Every target does its own set-up, idempotently, on a fresh Debian 12 machine with Python 3.11.
# make validate : the main job (RFT predictions, and the cross-fidelity comparison when present)
# make test     : the test suite (real LIGGGHTS, real built FMUs)
PYTHON ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
APT_STAMP := build/.apt-stamp
OUT    ?= build/validate

.PHONY: all setup venv apt validate test bench clean
all: validate

$(STAMP): pyproject.toml
	test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q -e '.[dev]'
	touch $@

venv: $(STAMP)

$(APT_STAMP): tools/setup-apt.sh
	bash tools/setup-apt.sh
	mkdir -p build && touch $@

apt: $(APT_STAMP)

setup: venv apt

# Further targets of each part (fmu, dem-*, bench-*) live in mk/*.mk.
include $(wildcard mk/*.mk)

# make validate SUITE=nightly (or a scene name, or a scene file); the last line names the report
SUITE  ?= quick
validate: setup fmu $(VALIDATE_DEPS)
	$(VPY) -m validation run $(SUITE) --out $(OUT)

# make test: every test, on TEST_WORKERS workers (pytest-xdist; tests/conftest.py keeps the tests that share a
# fixture, and so a LIGGGHTS folder, on one worker); TEST_WORKERS=0 runs them in this one process
TEST_WORKERS ?= 2
test: setup $(TEST_DEPS)
	$(VPY) -m pytest -q -rfEs -n $(TEST_WORKERS) --dist loadgroup $(PYTEST_ARGS)

bench: setup $(BENCH_DEPS)
	$(VPY) -m rft_model.bench --out build/bench/rft.json
	$(VPY) -m validation bench

clean:
	rm -rf build
