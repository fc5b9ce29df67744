# Reliability (included by the top-level Makefile): sanitizers, fuzzing, fault injection, soak.
#   make test-asan   ASan+UBSan tree build/asan: every ctest (valgrind ones excluded) + FMI sequences
#   make test-fuzz   short libFuzzer runs (seed corpus + -runs) of the three C parsers
#   make test-reliability   both, plus the pytest suite reliability/tests (fast settings)
#   make fuzz        longer runs: libFuzzer 60 s per parser, more hypothesis examples
#   make soak        10 min of repeated crossings (SIL, free running; SOAK_TIMING=realtime: the
#                    real-time loop, 10 min wall), figures -> BENCHMARKS.md
.PHONY: test-asan test-fuzz test-reliability-py test-reliability fuzz fuzz-build soak bench-reliability

REL := $(ROOT)/reliability
ASAN_BUILD := $(BUILD)/asan
FUZZ_BUILD := $(BUILD)/fuzz
SAN_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
# any report ends the process with an error (ctest then fails)
SAN_ENV := ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
FUZZ_TARGETS := fuzz_trajectory fuzz_bench_config fuzz_modeldesc fuzz_fmu_zip
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?= 3000
SOAK_MINUTES ?= 10
SOAK_TIMING ?= free

TEST_EXTRA += test-reliability

test-asan: build
	@$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_C_FLAGS="$(SAN_FLAGS)" -DCMAKE_CXX_FLAGS="$(SAN_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DPython3_EXECUTABLE=$(REL)/tools/python-asan -DRELIABILITY_SANITIZED=ON \
	  -DFMU_SUNDIALS_CACHE=$(BUILD)/sundials -DFMU_CROSS=OFF >/dev/null
	@$(CMAKE) --build $(ASAN_BUILD) -j$(JOBS)
	$(SAN_ENV) $(CTEST) --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) -E valgrind
	@# the hypothesis FMI call-sequence fuzzing again, on the sanitized FMUs (a report = a dead child)
	RELIABILITY_FMU_DIR=$(ASAN_BUILD)/fmu RELIABILITY_EXAMPLES=150 $(SAN_ENV) $(REL)/tools/python-asan -m pytest -q \
	  -p no:cacheprovider $(REL)/tests/test_fmi_fuzz.py

# libFuzzer needs clang; the harnesses link the parsers' own sources (fuzz/CMakeLists.txt)
fuzz-build: build
	@$(CMAKE) -S . -B $(FUZZ_BUILD) -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" \
	  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" \
	  -DPython3_EXECUTABLE=$(PY) -DRELIABILITY_FUZZ=ON \
	  -DFMU_SUNDIALS_CACHE=$(BUILD)/sundials -DFMU_CROSS=OFF >/dev/null
	@$(CMAKE) --build $(FUZZ_BUILD) -j$(JOBS) --target $(FUZZ_TARGETS)

# each harness: the committed corpus, then FUZZ_RUNS mutations with a fixed seed (reproducible);
# new inputs go to a fresh scratch dir, crashes to build/fuzz/<target>-crash-* (make fuzz keeps
# its finds in build/fuzz/new/<target> from run to run)
test-fuzz: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	  c=$${t#fuzz_}; rm -rf $(FUZZ_BUILD)/scratch/$$c; mkdir -p $(FUZZ_BUILD)/scratch/$$c; \
	  echo "fuzz: $$t ($(FUZZ_RUNS) runs)"; \
	  $(FUZZ_BUILD)/reliability/fuzz/$$t -runs=$(FUZZ_RUNS) -seed=1 -timeout=10 \
	    -artifact_prefix=$(FUZZ_BUILD)/$$c- $(FUZZ_BUILD)/scratch/$$c $(REL)/fuzz/corpus/$$c \
	    >$(FUZZ_BUILD)/$$t.log 2>&1 || { tail -40 $(FUZZ_BUILD)/$$t.log; exit 1; }; \
	done

fuzz: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	  c=$${t#fuzz_}; mkdir -p $(FUZZ_BUILD)/new/$$c; \
	  echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/reliability/fuzz/$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 \
	    -artifact_prefix=$(FUZZ_BUILD)/$$c- $(FUZZ_BUILD)/new/$$c $(REL)/fuzz/corpus/$$c \
	    >$(FUZZ_BUILD)/$$t.long.log 2>&1 || { tail -40 $(FUZZ_BUILD)/$$t.long.log; exit 1; }; \
	  tail -1 $(FUZZ_BUILD)/$$t.long.log; \
	done
	RELIABILITY_RANDOM=1 RELIABILITY_EXAMPLES=2000 $(PY) -m pytest -q $(REL)/tests -k "fuzz or scenario"

test-reliability-py: build
	$(PY) -m pytest -q $(REL)/tests

test-reliability: test-asan test-fuzz test-reliability-py

soak: build
	$(PY) $(REL)/soak.py --minutes $(SOAK_MINUTES) --timing $(SOAK_TIMING) --out $(BUILD)/soak-$(SOAK_TIMING) \
	  --report $(BUILD)/soak/report.md

# make bench: the soak's figures (a failed soak is reported, not fatal to the other benchmarks)
BENCH_TARGETS += bench-reliability
bench-reliability: build
	-$(MAKE) --no-print-directory soak
