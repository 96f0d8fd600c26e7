# The two commands of the README. Each installs what is missing, configures and
# builds, so either one works alone on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS ?= 2

.PHONY: all deps configure build demo test bench clean install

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

# QUICK=1: the short variants (under 5 minutes); tables in docs/bench/ (quick: docs/bench/quick/).
QUICK ?= 0
bench: build
	QUICK=$(QUICK) bash bench/run_all.sh $(BUILD_DIR)

# PREFIX=/usr/local by default; docs/deploy.md has the rest of a cell install.
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR)
