# plant_fmu: the FiveBar plant FMUs (included by the top-level Makefile).
# Tests: plant_fmu/tests/ (pytest, found through pyproject testpaths) and the ctest
# entries plant_fmu_threads, plant_fmu_cycles_valgrind (CMake).
.PHONY: bench-plant demo-plant
BENCH_TARGETS += bench-plant
DEMO_TARGETS += demo-plant

# real-time factors (C driver, fmpy), residual cost, MuJoCo beside it -> printed + JSON
bench-plant: build
	$(PY) $(ROOT)/plant_fmu/bench/bench_plant.py --build $(BUILD) --out $(ROOT)/results/plant/bench.json

# free and torque-driven crossings of a Type 2 singularity -> results/plant/*.png
demo-plant: build
	$(PY) $(ROOT)/plant_fmu/demo.py --fmu $(BUILD)/fmu/FiveBar.fmu --out $(ROOT)/results/plant
