# The two user commands: `make demo` and `make test`. `make` builds, `make bench` benchmarks.
BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build demo test bench bench-geodesy bench-layout sanitize sanitize-ci fuzz clean
SECONDS ?= 60

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@$(BUILD_DIR)/bin/quadcrust demo -o demo-out

test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

bench: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target quadcrust_bench quadcrust_voxel_bench quadcrust_crust_distance_bench
	@$(BUILD_DIR)/bin/quadcrust_bench
	@$(BUILD_DIR)/bin/quadcrust_voxel_bench
	@$(BUILD_DIR)/bin/quadcrust_crust_distance_bench

# The anisotropic-geodesics study (issue [A]); takes tens of minutes.
bench-geodesy: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target quadcrust_geodesy_bench
	@$(BUILD_DIR)/bin/quadcrust_geodesy_bench --out bench-out/geodesy

# The layout pipeline on clean shared models and broken variants of them (issue [P]): time and
# peak memory against the clean mesh's run; takes many minutes. BENCH_ARGS adds options.
bench-layout: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target quadcrust quadcrust_layout_bench
	@$(BUILD_DIR)/bin/quadcrust_layout_bench --out bench-out/layout $(BENCH_ARGS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (separate build folder).
sanitize: deps
	@cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUADCRUST_BUILD_BENCHMARKS=OFF \
	  -DQUADCRUST_SANITIZE=address,undefined >/dev/null
	@cmake --build build-sanitize -j $(JOBS)
	@ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-sanitize --output-on-failure -j $(JOBS)

# The part of `make sanitize` that CI runs (minutes, not an hour): the tests of what reads
# untrusted files under ASan + UBSan at -O1 — every io test (the readers, and the inputs past
# fuzz runs broke: io_fuzz_regressions_test) and the .vdb crust reader's (voxel_crust_io_test,
# voxel_crust_vdb_regressions_test). Only those tests and the libraries they link are built: no
# CLI, geodesy or layout. SANITIZE_TESTS chooses other test targets (a regex on their names,
# e.g. '^(io|voxel)_' for every voxel test too, which adds their slow brute-force checks);
# tests that run the CLI need `make sanitize`.
SANITIZE_TESTS ?= ^(io_.*|voxel_crust_io_test|voxel_crust_vdb_regressions_test)$$
SANITIZE_CI_DIR ?= build-sanitize-ci
sanitize-ci: deps
	@cmake -S . -B $(SANITIZE_CI_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
	  -DQUADCRUST_BUILD_BENCHMARKS=OFF -DQUADCRUST_SANITIZE=address,undefined -DQUADCRUST_TESTS='$(SANITIZE_TESTS)' >/dev/null
	@cmake --build $(SANITIZE_CI_DIR) -j $(JOBS) --target quadcrust_tests
	@ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(SANITIZE_CI_DIR) --output-on-failure -j $(JOBS)

# Every reader's libFuzzer harness for SECONDS seconds each (clang).
fuzz: deps
	@scripts/fuzz.sh $(SECONDS)

clean:
	@rm -rf $(BUILD_DIR) build-sanitize build-sanitize-ci build-fuzz
