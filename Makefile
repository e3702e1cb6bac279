# lazo — the two commands of the README:
#   make run    installs what is needed, builds, and runs the main job on bundled data
#   make test   installs what is needed, builds, and runs every test (what CI runs)
# Other targets: check, build, test-release, test-sanitize, cross, bench, bench-look, fuzz, fuzz-merge, docs-examples, clean.

JOBS ?= $(shell nproc)
BUILD := build/release
LAZO := $(BUILD)/bin/lazo

.PHONY: run test check bootstrap build test-release test-sanitize cross bench bench-look fuzz fuzz-merge clean

bootstrap:
	@scripts/bootstrap

build: bootstrap
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)

run: build
	@scripts/run-demo $(LAZO)

test: bootstrap
	@scripts/run-tests

# The developer's loop (docs/reliability.md, "CI time"): an incremental release build of what it
# runs, then the core and host unit tests and the CLI bad-input table (in-process). No bootstrap:
# it is for a checkout that has run `make run` or `make test` once.
check:
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS) --target lazo_check_tests
	@ctest --preset release -j $(JOBS) -R '^(core|host)\.|^tools\.bad_input'

# The QEMU checks (ctest -L qemu) run the images of the cortex-m3 build.
test-release: build cross
	@ctest --preset release -j $(JOBS)

test-sanitize: bootstrap
	@cmake --preset debug >/dev/null
	@cmake --build --preset debug -j $(JOBS)
	@ctest --preset debug -j $(JOBS)

cross: bootstrap
	@cmake --preset cortex-m3 >/dev/null
	@cmake --build --preset cortex-m3 -j $(JOBS)

bench: build
	@bench/run_peers.sh

# The whole `lazo look` process (CSV to /dev/null) against satellite.js's loop on the same
# 900,001 samples, in one run (bench/README.md, "lazo look against satellite.js").
bench-look: build
	@bench/run_look_peers.sh --no-build

# Exploratory fuzzing (not a gate: what it tries depends on the machine, the path and the time):
# every target, or FUZZ_TARGETS, for FUZZ_TIME seconds each, FUZZ_JOBS at once. Findings are
# kept in build/fuzz/fuzz-artifacts; `make fuzz-merge` folds the new coverage into
# tests/fuzz/corpus/, which `make test` replays (docs/reliability.md).
FUZZ_TIME ?= 600
FUZZ_JOBS ?= 2
FUZZ_TARGETS ?=
fuzz: bootstrap
	@tests/fuzz/run_fuzz.sh --keep-going --time $(FUZZ_TIME) -j $(FUZZ_JOBS) $(FUZZ_TARGETS)

fuzz-merge: bootstrap
	@tests/fuzz/run_fuzz.sh --merge $(FUZZ_TARGETS)

clean:
	rm -rf build

# docs/accuracy.md and data/dp-age.csv from ../shared/data (extended tier; LAZO_DATA_DIR overrides).
.PHONY: accuracy
accuracy: build
	@scripts/accuracy $(LAZO)

# Rewrite the expected outputs of the command examples in README.md and docs/*.md from real runs
# of this build (docs/examples.md); review `git diff` before committing. ctest docs.examples
# checks them and never rewrites.
.PHONY: docs-examples
docs-examples: bootstrap
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS) --target lazo lazo-board
	@/usr/bin/python3 scripts/doc-examples --update --bin $(BUILD)/bin $(DOCS)

# Formats every tracked C/C++ file in place with .clang-format (clang-format 14, which
# scripts/bootstrap installs); ctest style.format fails on a file it would change (docs/style.md).
.PHONY: format
format: bootstrap
	@/usr/bin/python3 scripts/check-format --fix -j $(JOBS)
