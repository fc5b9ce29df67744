# Controller library rules (included by the top-level Makefile).
.PHONY: bench-controller test-controller

# Median cost of one control step (< 2 us); figures go to BENCHMARKS.md.
bench-controller: build
	$(BUILD)/bin/bench_controller_step 50

# Only the controller's tests (ctest + pytest); `make test` runs them all anyway.
test-controller: build
	$(CTEST) --test-dir $(BUILD) --output-on-failure -R '^controller_'
	$(PY) -m pytest controller/tests

BENCH_TARGETS += bench-controller
