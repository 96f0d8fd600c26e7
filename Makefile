# The two commands of the README. Each installs what is missing, configures and
# builds, so either one works alone on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS ?= 2

.PHONY: all deps configure build demo test bench fuzz clean install

all: build

deps:
	@bash deploy/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then cmake --preset default -B $(BUILD_DIR); fi

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

demo: build
	$(BUILD_DIR)/bin/vacgrasp run config/graphs/demo.yaml --duration 40 --max-samples 19

test: build
	ctest --test-dir $(BUILD_DIR) -j$(JOBS) --output-on-failure --timeout 300

bench: build
	bash bench/run_all.sh $(BUILD_DIR)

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
