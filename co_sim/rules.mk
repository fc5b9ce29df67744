# co_sim: co-simulation, experiments, Monte Carlo, SSP (included by the top-level Makefile).
COSIM_SCEN := $(ROOT)/co_sim/scenarios
COSIM_SSP := $(BUILD)/ssp/FiveBarSystem.ssp
COSIM_MC_SAMPLES ?= 200
COSIM_DEMO_MC_SAMPLES ?= 50

.PHONY: cosim-prereqs demo-cosim montecarlo ssp-cosim bench-cosim
BENCH_TARGETS += bench-cosim
DEMO_TARGETS += demo-cosim

# FMUs and controller library come from `build`; the planner's trajectories from its rule.
cosim-prereqs: build trajectories-default

# the co_sim tests need the planner's trajectories
test-py: cosim-prereqs

# experiments 1-3 and 5 (+ a small Monte Carlo) -> results/cosim/REPORT.md, then the docs'
# figures (docs/figures/figures.json and the generated blocks of README.md, co_sim/README.md)
# (after demo-plant: the figures step reads results/plant too)
demo-cosim: cosim-prereqs ssp-cosim demo-plant
	$(PY) -m co_sim demo --out $(ROOT)/results/cosim --montecarlo-samples $(COSIM_DEMO_MC_SAMPLES)
	$(PY) -m co_sim figures --results $(ROOT)/results/cosim

# experiment 4: criterion + full CTC vs robust + multi-model CTC over model errors; and the
# false alarms of experiment 6's estimator over the same draws (all COSIM_MC_SAMPLES)
montecarlo: cosim-prereqs
	$(PY) -m co_sim montecarlo $(COSIM_SCEN)/criterion-full.toml $(COSIM_SCEN)/robust-multimodel.toml \
	  --samples $(COSIM_MC_SAMPLES) --out $(ROOT)/results/montecarlo
	$(PY) -m co_sim.failed_crossings --out $(ROOT)/results/failed_crossings \
	  --montecarlo-samples $(COSIM_MC_SAMPLES)

# plant + controller FMUs as one SSP (co_sim/ssp/SystemStructure.ssd), runnable with fmpy.ssp
ssp-cosim: cosim-prereqs
	$(PY) -m co_sim ssp --out $(COSIM_SSP) --trajectory $(BUILD)/trajectories/robust.csv

bench-cosim: cosim-prereqs
	$(PY) -m co_sim.bench
