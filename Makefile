# The two commands of the README, and a few more for developers.
#   make run    install what is missing, build, run the main job
#   make test   install what is missing, build, run the whole test suite
# Works as root (apt-get) or as a user with sudo, on Debian 12.

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
PSE := $(BUILD_DIR)/bin/pse

# Every Debian package the build needs (DESIGN.md §4; deploy/Dockerfile's
# build stage installs exactly these with `make deps-build`) …
BUILD_PACKAGES := \
  build-essential cmake ccache pkg-config \
  cyclonedds-dev cyclonedds-tools \
  libprotobuf-dev protobuf-compiler \
  prometheus-cpp-dev libspdlog-dev \
  libgtest-dev libgmock-dev libyaml-cpp-dev \
  libeigen3-dev libbullet-dev \
  libtorch-dev libgloo-dev libopenblas0-pthread libtcmalloc-minimal4 \
  libcpp-httplib-dev libssl-dev libonnx-dev
# … and the programs the tools and tests run: gnuplot (pse experiment's
# plots), docker-compose (validates deploy/docker-compose.yml; no Docker
# engine needed), prometheus (the scrape integration test's real server).
TOOL_PACKAGES := gnuplot-nox docker-compose prometheus
DEB_PACKAGES := $(BUILD_PACKAGES) $(TOOL_PACKAGES)

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# libFuzzer for every decoder of outside input (fuzz/): a second tree built
# with clang, ASan and UBSan. `make fuzz SECONDS=60` runs each fuzzer that
# long; `make test` runs each on a fixed number of inputs from its corpus.
FUZZ_DIR ?= build-fuzz
FUZZ_PACKAGES := clang libclang-rt-14-dev
FUZZERS := config weights chunk sim_state symmetry checkpoint
SECONDS ?= 60
FUZZ_TEST_RUNS ?= 50000

# ONNX Runtime for the ONNX export's parity test (tests/onnx_export_test.cc):
# not in Debian; npm's onnxruntime-node carries its CPU runtime inside the
# package. --ignore-scripts: its post-install download would fail here.
ONNXRUNTIME_NODE := onnxruntime-node@1.20.1
NPM_DIR := $(BUILD_DIR)/npm

.PHONY: all deps deps-build deps-node deps-node-debian configure build run test test-sanitize bench clean fuzz fuzz-build fuzz-corpus onnxruntime

all: build

# Installs only what is missing; `apt-get update` runs once, and only then.
define install_missing
	@missing=""; \
	for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make: installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update && \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	fi
endef

deps:
	$(call install_missing,$(DEB_PACKAGES))

deps-build:
	$(call install_missing,$(BUILD_PACKAGES))

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

configure: deps $(BUILD_DIR)/CMakeCache.txt

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job: a local training cluster on the default config — replay,
# quantifier, learner and the config's actors as supervised processes on the
# loopback DDS bus, with a live status line (Ctrl-C stops everything; run it
# again and the learner resumes from its newest checkpoint in RUN_DIR).
RUN_DIR ?= runs/formation_change
run: build
	$(PSE) config check configs/formation_change.pbtxt --quiet
	$(PSE) up --config configs/formation_change.pbtxt --out $(RUN_DIR)

# Debian's nodejs and npm, unless a node and npm are on PATH already.
deps-node:
	@if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then \
	  $(MAKE) --no-print-directory deps-node-debian; fi
deps-node-debian:
	$(call install_missing,nodejs npm)

# Once: a folder the build owns. A failed install is said, and the parity test
# then says it is skipped (never silently).
onnxruntime: deps-node
	@if [ ! -f $(NPM_DIR)/node_modules/onnxruntime-node/package.json ]; then \
	  echo "make: installing $(ONNXRUNTIME_NODE) into $(NPM_DIR) (npm install --ignore-scripts)"; \
	  mkdir -p $(NPM_DIR) && npm install --prefix $(NPM_DIR) --ignore-scripts --no-audit --no-fund --no-save \
	    $(ONNXRUNTIME_NODE) || echo "make: npm install $(ONNXRUNTIME_NODE) FAILED: onnx_export_test will skip its ONNX Runtime parity case"; \
	fi

test: build fuzz-build onnxruntime
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	fuzz/run_fuzzers.sh $(FUZZ_DIR) runs=$(FUZZ_TEST_RUNS) $(FUZZERS)
	$(MAKE) --no-print-directory test-sanitize

fuzz-build: configure
	$(call install_missing,$(FUZZ_PACKAGES))
	[ -f $(FUZZ_DIR)/CMakeCache.txt ] || cmake -S . -B $(FUZZ_DIR) -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DPSE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers

# The unit tests that do not load LibTorch, built with ASan + UBSan (Debian's
# LibTorch is not instrumented; the learner tests stay in `make test`).
SANITIZE_DIR ?= build-sanitize
SANITIZE_TESTS := config_test flags_test bus_test metrics_test sha256_test symmetry_test sim_test gae_test \
  element_draw_test replay_test actor_credit_test grid_summary_test actor_test security_test worker_thread_test \
  quantifier_test replay_server_test
test-sanitize: configure
	[ -f $(SANITIZE_DIR)/CMakeCache.txt ] || cmake -S . -B $(SANITIZE_DIR) -DPSE_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build $(SANITIZE_DIR) -j $(JOBS) --target $(SANITIZE_TESTS)
	cd $(SANITIZE_DIR) && ctest --output-on-failure -j $(JOBS) -R '^($(subst $(eval) ,|,$(SANITIZE_TESTS)))$$'

fuzz: fuzz-build
	fuzz/run_fuzzers.sh $(FUZZ_DIR) seconds=$(SECONDS) $(FUZZERS)

# Rewrites the committed seed corpus from real messages (fuzz/make_corpus.cc).
fuzz-corpus: build
	cmake --build $(BUILD_DIR) --target make_corpus
	mkdir -p fuzz/corpus/weights fuzz/corpus/chunk fuzz/corpus/sim_state fuzz/corpus/symmetry fuzz/corpus/checkpoint fuzz/corpus/config
	$(BUILD_DIR)/bin/make_corpus fuzz/corpus
	rm -rf $(BUILD_DIR)/corpus-train && $(BUILD_DIR)/bin/pse train --config configs/tiny.pbtxt --steps 700 --out $(BUILD_DIR)/corpus-train
	cp $(BUILD_DIR)/corpus-train/checkpoints/ckpt-00000014.pb fuzz/corpus/checkpoint/tiny_mappo
	cp configs/*.pbtxt fuzz/corpus/config/

bench: build
	$(PSE) bench sim --json
	$(PSE) bench bus --json
	$(PSE) bench inference --json
	$(PSE) bench learner --json
	$(PSE) bench pipeline --json

clean:
	rm -rf $(BUILD_DIR) $(FUZZ_DIR) $(SANITIZE_DIR)
