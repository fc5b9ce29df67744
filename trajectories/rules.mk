# trajectories/: the CasADi planner (included by the top-level Makefile).
#   make trajectories-default   build/trajectories/{naive,criterion,robust}.csv (co_sim scenarios use them)
#   make test-trajectories      the planner's pytest suite
#   make bench-trajectories     planning time per variant -> BENCHMARKS.md figures
.PHONY: trajectories-default test-trajectories bench-trajectories

# `make` builds what the README's commands need: the default trajectories too
all: trajectories-default

TRAJ_DIR := $(BUILD)/trajectories
TRAJ_VARIANTS := naive criterion robust
TRAJ_DEPS := $(wildcard $(ROOT)/trajectories/*.py) $(ROOT)/trajectories/planner.toml \
             $(ROOT)/fivebar_params/fivebar.toml $(VENV_STAMP)

$(TRAJ_DIR)/%.csv: $(TRAJ_DEPS)
	@mkdir -p $(TRAJ_DIR)
	$(PY) -m trajectories plan --variant $* --out $@ --quiet

trajectories-default: $(addprefix $(TRAJ_DIR)/,$(addsuffix .csv,$(TRAJ_VARIANTS)))

test-trajectories: build
	$(PY) -m pytest trajectories

bench-trajectories: setup
	$(PY) -m trajectories.bench

BENCH_TARGETS += bench-trajectories
