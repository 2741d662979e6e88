# Baustelle's front door. `make demo` runs the main job; `make test` runs every test.
.PHONY: all deps build test slurm-test asan fuzz demo bench format clean

JOBS ?= $(shell nproc)
BIN := build/bin/baustelle
OUT ?= out
FUZZ_SECONDS ?= 60

all: build

deps:
	@bash scripts/install-deps.sh

# The release build, and the Python module installed into the user's site-packages
# (docs/python.md): `python3 -c "import baustelle"` works after it.
build: deps
	@cmake --preset release >/dev/null
	@cmake --build build -j $(JOBS)
	@cmake --install build --component python >/dev/null

# Every test: the release CLI's end-to-end tests, the unit tests under ASan+UBSan, the fuzz
# harnesses for TEST_FUZZ_SECONDS each (scripts/test.sh).
TEST_FUZZ_SECONDS ?= 5
test: deps
	@JOBS=$(JOBS) bash scripts/test.sh $(TEST_FUZZ_SECONDS)

# `baustelle sweep --runner slurm` against a real Slurm started on this machine alone (munged,
# slurmctld, slurmd in a temporary folder; as root): tests/slurm/slurm_sweep.sh.
slurm-test: build
	@bash tests/slurm/slurm_sweep.sh $(BIN)

asan: deps
	@cmake --preset asan >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@ctest --preset asan -j $(JOBS)

# libFuzzer harnesses of every input format (clang, ASan; fuzz/README.md), FUZZ_SECONDS each.
fuzz: deps
	@JOBS=$(JOBS) bash scripts/fuzz.sh $(FUZZ_SECONDS)

demo: build
	@bash scripts/demo.sh $(BIN) $(OUT)

bench: build
	@cmake --build build -j $(JOBS) --target benchmarks
	@bash scripts/bench.sh build/bin $(OUT)/bench

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build build-debug build-asan build-fuzz
