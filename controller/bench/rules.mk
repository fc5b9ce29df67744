# Bench runtime (controller/bench): included from the top-level Makefile.
# Its tests run in `make test` (ctest bench_units, pytest controller/bench/tests).
.PHONY: bench-runtime bench-cia402 test-bench
BENCH_TARGETS += bench-runtime bench-cia402
# the top-level `bench` rule is read before this file: name the prerequisite explicitly
bench: bench-runtime bench-cia402

bench-runtime: build
	$(PY) $(ROOT)/controller/bench/tools/bench_runtime.py --out $(BUILD)/bench-runtime
	$(BUILD)/bin/bench_log_writer $(BUILD)/bench-runtime/log_writer.csv

bench-cia402: build
	$(PY) $(ROOT)/controller/bench/tools/bench_cia402.py --out $(BUILD)/bench-cia402

test-bench: build
	$(CTEST) --test-dir $(BUILD) --output-on-failure -R bench_units
	$(PY) -m pytest -q $(ROOT)/controller/bench/tests
