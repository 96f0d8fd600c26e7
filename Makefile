# The two commands of the README. Each installs what is missing, configures and
# builds, so either one works alone on a fresh Debian 12 machine.
JOBS ?= 2
# `make test SANITIZE=address,undefined`: the same suite, built with those
# sanitizers in a folder of its own (build-sanitize), so build/ stays as it is.
SANITIZE ?=
ifneq ($(SANITIZE),)
BUILD_DIR ?= build-sanitize
SANITIZE_FLAGS := -DVACGRASP_SANITIZE=$(SANITIZE) -DVACGRASP_BUILD_BENCH=OFF
# Leak reports come from libraries we do not own (Fast DDS keeps singletons until exit).
export ASAN_OPTIONS ?= detect_leaks=0:abort_on_error=0:allow_user_segv_handler=1
export UBSAN_OPTIONS ?= print_stacktrace=1:halt_on_error=1
endif
BUILD_DIR ?= build

.PHONY: all deps configure build demo test bench fuzz clean install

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
	ctest --test-dir $(BUILD_DIR) -j$(JOBS) --output-on-failure --timeout 300

# QUICK=1: the short variants (under 5 minutes); tables in docs/bench/ (quick: docs/bench/quick/).
QUICK ?= 0
bench: build
	QUICK=$(QUICK) bash bench/run_all.sh $(BUILD_DIR)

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
