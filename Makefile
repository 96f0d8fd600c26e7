# The two commands of the README. Each installs what is missing, configures and
# builds, so either one works alone on a fresh Debian 12 machine.
JOBS ?= 2
# `make test SANITIZE=address,undefined`: the same suite, built with those
# sanitizers in a folder of its own (build-sanitize), so build/ stays as it is.
SANITIZE ?=
ifneq ($(SANITIZE),)
BUILD_DIR ?= build-sanitize
SANITIZE_FLAGS := -DVACGRASP_SANITIZE=$(SANITIZE) -DVACGRASP_BUILD_BENCH=OFF \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
# Leak checking is on; tests/sanitizers/lsan.supp names the leaks of libraries we
# do not own (each entry says why), ubsan.supp their undefined behaviour. The
# environment reaches every process a test starts (vacgrasp, python, node).
# A sanitized test runs several times slower: CMake scales the tests' own
# TIMEOUTs (VACGRASP_TEST_TIMEOUT_SCALE), TEST_TIMEOUT is for the others.
# new_delete_type_mismatch=0: Fast DDS 2.9 (Debian's) deletes every writer's statistics
# part (allocated as StatisticsWriterImpl, 88 bytes) through a 56-byte type inside
# RTPSWriter::~RTPSWriter, both in libfastrtps, so ASan stops every process that closes
# a Fast DDS writer. ASan has no per-library suppression for this check; it is off for
# the whole process (ASan's other checks stay on).
export ASAN_OPTIONS ?= detect_leaks=1:abort_on_error=0:allow_user_segv_handler=1:new_delete_type_mismatch=0
export LSAN_OPTIONS ?= suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS ?= print_stacktrace=1:halt_on_error=1:suppressions=$(CURDIR)/tests/sanitizers/ubsan.supp
TEST_TIMEOUT ?= 1200
endif
BUILD_DIR ?= build
TEST_TIMEOUT ?= 300

# `make test-sanitize-libs` (CI runs it after `make test`): the libraries' tests
# (tests/libs and libs/mcap's own, no DDS) built with ASan and UBSan in
# build-sanitize, leak checking on, UBSan fatal. Only these targets are built, so
# it costs a fraction of a full sanitized build (docs/benchmarks.md, sanitizers).
SANITIZE_LIB_TESTS := params_test config_file_test vacgrasp_cdr_tests cloud_io_test \
  vacgrasp_grasp_tests vacgrasp_grasp_agreement_tests vacgrasp_grasp_planner_test \
  vacgrasp_grasp_merged_grasp_test vacgrasp_grasp_parallel_planner_test vacuum_gripper_test \
  true_physics_test vacgrasp_mcap_tests vacgrasp_mcap_conformance_test
SANITIZE_LIB_DIR ?= build-sanitize
SANITIZE_LIB_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:allow_user_segv_handler=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

.PHONY: all deps configure build demo test test-sanitize-libs bench bench-hmi-campaign fuzz clean install

all: build

deps:
	@bash deploy/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then cmake --preset default -B $(BUILD_DIR) $(SANITIZE_FLAGS); fi

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

demo: build
	@echo "vacgrasp demo: the operator page is at http://127.0.0.1:8080/ while the demo runs (docs/hmi.md)"
	$(BUILD_DIR)/bin/vacgrasp run config/graphs/demo.yaml --duration 90

test: build
	ctest --test-dir $(BUILD_DIR) -j$(JOBS) --output-on-failure --timeout $(TEST_TIMEOUT)

test-sanitize-libs: deps
	@if [ ! -f $(SANITIZE_LIB_DIR)/build.ninja ]; then cmake --preset default -B $(SANITIZE_LIB_DIR) \
	  -DVACGRASP_SANITIZE=address,undefined -DVACGRASP_BUILD_BENCH=OFF \
	  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"; fi
	cmake --build $(SANITIZE_LIB_DIR) -j$(JOBS) --target $(SANITIZE_LIB_TESTS)
	@# The tests of the executables built here: tests/libs and tests/mcap, less the
	@# placeholders of those not built and the TypeScript reader (node, not ours).
	$(SANITIZE_LIB_ENV) ctest --test-dir $(SANITIZE_LIB_DIR)/tests/libs -j$(JOBS) --output-on-failure --timeout 300 \
	  -E '_NOT_BUILT$$'
	$(SANITIZE_LIB_ENV) ctest --test-dir $(SANITIZE_LIB_DIR)/tests/mcap -j$(JOBS) --output-on-failure --timeout 300 \
	  -E '_NOT_BUILT$$|^McapFilesReadByReferenceTypeScriptReader$$'

# QUICK=1: the short variants (under 5 minutes); tables in docs/bench/ (quick: docs/bench/quick/).
QUICK ?= 0
bench: build
	QUICK=$(QUICK) bash bench/run_all.sh $(BUILD_DIR)

# Issue 12's latency bar (the operator page and the Foxglove bridge with a client
# each grow the p99 by <= 1 ms): short alternating runs pooled, a bootstrap over
# the pairs (bench/hmi/campaign.sh; docs/benchmarks.md "HMI latency campaign").
# Appends to CAMPAIGN_RAW (resumable); CAMPAIGN_CHUNKS locked runs of ~9 minutes.
CAMPAIGN_RAW ?= $(BUILD_DIR)/bench_hmi/campaign.jsonl
CAMPAIGN_CHUNKS ?= 3
bench-hmi-campaign: build
	bash bench/hmi/campaign.sh $(BUILD_DIR) $(CAMPAIGN_RAW) $(CAMPAIGN_CHUNKS)

# Every fuzz target of tests/fuzz (libFuzzer + ASan + UBSan, Debian's clang) in
# its own build folder, each run for FUZZ_SECONDS from the seeds in
# tests/fuzz/corpus/; fails when a target finds a crash (the input is kept in
# $(FUZZ_DIR)/fuzz-artifacts/). Not part of `make test`.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
fuzz: deps
	@if [ ! -f $(FUZZ_DIR)/build.ninja ]; then CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -G Ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVACGRASP_FUZZ=ON -DVACGRASP_BUILD_TESTS=OFF -DVACGRASP_BUILD_BENCH=OFF; fi
	cmake --build $(FUZZ_DIR) -j$(JOBS) --target fuzz_targets
	bash tests/fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS)

# PREFIX=/usr/local by default; docs/deploy.md has the rest of a cell install.
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR)
