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

test: setup $(TEST_DEPS)
	$(VPY) -m pytest -q -rfEs $(PYTEST_ARGS)

bench: setup $(BENCH_DEPS)
	$(VPY) -m rft_model.bench --out build/bench/rft.json
	$(VPY) -m validation bench

clean:
	rm -rf build
