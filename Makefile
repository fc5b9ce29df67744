# Five-bar Type 2 crossing: top-level commands (see README.md).
#   make        build everything into build/
#   make test   every test (ctest + pytest), after all set-up
#   make demo   the main job: experiments, plots and report into results/
#   make bench  benchmarks (figures go into BENCHMARKS.md by hand, with the command)
# Each component adds its own rules in <component>/rules.mk (test-*, bench-*, demo-*).
SHELL := /bin/bash
.DEFAULT_GOAL := all
ROOT := $(abspath .)
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
BUILD := $(ROOT)/build
CMAKE ?= /usr/bin/cmake
CTEST ?= /usr/bin/ctest
JOBS ?= 2
BUILD_TYPE ?= Release
SYSTEM_STAMP := $(BUILD)/.system-stamp
VENV_STAMP := $(VENV)/.stamp

.PHONY: all setup build test test-c test-py demo bench clean distclean
# Components append to these (in their rules.mk).
BENCH_TARGETS :=
DEMO_TARGETS :=
TEST_EXTRA :=

# --- set-up: Debian packages, then the pinned Python environment -------------
$(SYSTEM_STAMP): tools/setup_system.sh
	@tools/setup_system.sh
	@mkdir -p $(BUILD) && touch $@

$(VENV_STAMP): requirements.txt
	@test -x $(PY) || python3 -m venv $(VENV)
	@echo "setup: installing pinned Python packages into .venv"
	@$(PY) -m pip install -q --disable-pip-version-check -r requirements.txt
	@# the repository root on the venv's path: python -m trajectories / co_sim work from anywhere
	@echo "$(ROOT)" > $$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/fivebar-repo.pth
	@touch $@

setup: $(SYSTEM_STAMP) $(VENV_STAMP)

# --- build ------------------------------------------------------------------
build: setup
	@$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DPython3_EXECUTABLE=$(PY) >/dev/null
	@$(CMAKE) --build $(BUILD) -j$(JOBS)

all: build

-include $(wildcard */rules.mk)

# --- test -------------------------------------------------------------------
test-c: build
	$(CTEST) --test-dir $(BUILD) --output-on-failure -j$(JOBS)

test-py: build
	$(PY) -m pytest

test: test-c test-py $(TEST_EXTRA)

demo: build $(DEMO_TARGETS)

bench: build $(BENCH_TARGETS)

clean:
	rm -rf $(BUILD)

distclean: clean
	rm -rf $(VENV) results
-include controller/bench/rules.mk
