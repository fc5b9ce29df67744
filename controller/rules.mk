# Controller library rules (included by the top-level Makefile).
.PHONY: bench-controller bench-controller-compare test-controller

# Median cost of one control step (< 2 us); figures go to BENCHMARKS.md.
bench-controller: build
	$(BUILD)/bin/bench_controller_step 50

# The same bench against a baseline revision, side by side in one invocation: wall clock
# alternated, closed-loop outputs byte for byte, callgrind instructions per step (valgrind).
# BASE = a git revision, default the branch point with main.
bench-controller-compare: build
	controller/perf/compare_step.sh $${BASE:-$$(git merge-base HEAD main)} 3 20

# Only the controller's tests (ctest + pytest); `make test` runs them all anyway.
test-controller: build
	$(CTEST) --test-dir $(BUILD) --output-on-failure -R '^controller_'
	$(PY) -m pytest controller/tests

BENCH_TARGETS += bench-controller
