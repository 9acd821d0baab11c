# The project's entry points. `make test` is what CI runs (.ci/run) and what
# the README calls the test command: it does all set-up itself.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf
OUT ?= out

.PHONY: test lint rust-test doc bench paper nostd size bench-gait

## All checks: formatting, lints, Rust tests, docs, no_std and size budgets,
## Python tests.
test: lint rust-test doc nostd size py-test nengo-smoke

lint:
	python3 checks/import_cycles.py
	python3 checks/doc_paths.py
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

rust-test: firmware qemu
	$(CARGO) test --workspace

doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

## Benchmarks side by side with their peers (each target installs its peer).
bench: bench-gait bench-py bench-qmaze bench-snn bench-sim bench-ray

## The main job: both experiments end to end.
paper:
	$(CARGO) run --release --example paper -- --out $(OUT)

## Python: one venv (.venv) with pinned tools, the wheel built by maturin and
## installed, then every test in tests/python (pytest exits non-zero, also on
## "no tests collected").
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python

$(VENV)/.installed: tests/python/requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -r tests/python/requirements.txt
	touch $@

.PHONY: py-install py-test bench-py
py-install: $(VENV)/.installed
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VPY) -m pip install -q --no-build-isolation --force-reinstall --no-deps ./crates/pyhexapod

# -p no:nengo: Nengo's pytest plugin (installed with nengo) needs pytest < 8;
# it is only for Nengo's own suite (make nengo-suite, own venv).
# pytest-xdist: PY_TEST_WORKERS processes (default one a core), a test file's
# tests in one of them (--dist loadfile: a module's fixtures, such as the
# local Ray of test_search, are made once).
PY_TEST_WORKERS ?= auto
py-test: py-install
	$(VPY) -m pytest tests/python -q -p no:cacheprovider -p no:nengo -n $(PY_TEST_WORKERS) --dist loadfile

## Nengo 4.1's own test suite (pytest --pyargs nengo, its plugin's
## nengo_simulator option, tests/nengo/pytest.ini) against
## pyhexapod.nengo.Simulator and, for the baseline, the reference simulator,
## in their own venv (the plugin needs pytest < 8). Prints both pass counts
## and the share of the reference's passes that ours passes too. Not part of
## `make test`; nengo-smoke (in `make test`) runs the tests in tests/nengo/smoke.txt.
NENGO_VENV := .venv-nengo
NENGO_PY := $(NENGO_VENV)/bin/python
$(NENGO_VENV)/.installed: tests/nengo/requirements.txt
	$(PYTHON) -m venv $(NENGO_VENV)
	$(NENGO_PY) -m pip install -q --upgrade pip
	$(NENGO_PY) -m pip install -q -r tests/nengo/requirements.txt
	touch $@

.PHONY: nengo-install nengo-suite nengo-smoke nengo-speed
nengo-install: $(NENGO_VENV)/.installed
	PATH="$(abspath $(NENGO_VENV))/bin:$$PATH" $(NENGO_PY) -m pip install -q --no-build-isolation --force-reinstall --no-deps ./crates/pyhexapod

nengo-suite: nengo-install
	$(NENGO_PY) tests/nengo/run_suite.py --out $(OUT)/nengo-suite $(if $(NENGO_ARGS),-- $(NENGO_ARGS))

nengo-smoke: nengo-install
	$(NENGO_PY) tests/nengo/run_suite.py --smoke --out $(OUT)/nengo-smoke

## The escape network on nengo.Simulator and on pyhexapod.nengo.Simulator at
## 4 x 100 and 4 x 5000 neurons, with SciPy (BsrDotInc) and without: probe
## data equal, run-phase times and ratio
## (docs/nengo.md). Not part of make test.
nengo-speed: nengo-install
	$(NENGO_PY) examples/python/escape_nengo.py --neurons 100 --repeats 3 --out $(OUT)/python
	$(NENGO_PY) examples/python/escape_nengo.py --neurons 100 --repeats 3 --without-scipy
	$(NENGO_PY) examples/python/escape_nengo.py --neurons 5000 --repeats 3
	$(NENGO_PY) examples/python/escape_nengo.py --neurons 5000 --repeats 3 --without-scipy

## Python-to-Rust call overhead of a simulation step and vectorised env throughput.
bench-py: py-install
	$(CARGO) build --release --example walk
	$(VPY) benches/py/bench_step.py

## The gait search's walks in this process and on a local Ray with 1 and 2
## workers, both presets (docs/scaling.md).
.PHONY: bench-ray
bench-ray: py-install
	$(VPY) benches/py/bench_ray.py --preset accurate
	$(VPY) benches/py/bench_ray.py --preset fast

## Q-learning maze: the reference algorithm in Python with a pandas table (as
## the reference code), the same with numpy, and qmaze, on the same maze and
## episode count in one run; prints steps/s and the ratios.
.PHONY: bench-qmaze
bench-qmaze:
	test -x .venv-bench-qmaze/bin/python || python3 -m venv .venv-bench-qmaze
	.venv-bench-qmaze/bin/python -m pip install -q pandas numpy
	$(CARGO) build --release --example qmaze
	.venv-bench-qmaze/bin/python benches/peers/qmaze_peer.py --ours "$(CARGO) run --quiet --release --example qmaze --"

## qmaze against the reference algorithm written independently in numpy: the
## mean steps per episode in early, middle and late windows over 50 seeds agree
## within 3 combined standard errors (benches/peers/qmaze_equiv.py).
.PHONY: equiv-qmaze equiv
equiv-qmaze:
	test -x .venv-bench-qmaze/bin/python || python3 -m venv .venv-bench-qmaze
	.venv-bench-qmaze/bin/python -m pip install -q "pandas==3.1.1" "numpy==2.4.6"
	$(CARGO) build --release --example qmaze
	.venv-bench-qmaze/bin/python benches/peers/qmaze_equiv.py --ours "$(CARGO) run --quiet --release --example qmaze --"

## Both statistical equivalence checks (CI runs them after make test).
equiv: equiv-qmaze equiv-snn

## gait-core without std: the thumbv7em build (when the target is installed)
## and a host static library that fails to link if std leaks in.
CHECKS_DIR = $(abspath $(or $(CARGO_TARGET_DIR),target))/checks
HAVE_THUMB = $(shell rustup target list --installed 2>/dev/null | grep -qx $(THUMB) && echo yes)
nostd:
ifeq ($(HAVE_THUMB),yes)
	$(CARGO) build -p gait-core --target $(THUMB) --release
else
	@echo "note: target $(THUMB) is not installed (rustup target add $(THUMB)); falling back to the host no_std check only"
endif
	$(CARGO) build --manifest-path checks/nostd-host/Cargo.toml --release --target-dir $(CHECKS_DIR)

## Firmware-like probe (full engine tick) for thumbv7em: text budget 16 KiB.
SIZE_BUDGET_BYTES := 16384
size:
ifeq ($(HAVE_THUMB),yes)
	$(CARGO) build --manifest-path checks/size-probe/Cargo.toml --release --target $(THUMB) --target-dir $(CHECKS_DIR)
	python3 checks/elf_text_size.py $(CHECKS_DIR)/$(THUMB)/release/gait-core-size-probe $(SIZE_BUDGET_BYTES)
else
	@echo "note: target $(THUMB) is not installed (rustup target add $(THUMB)); cannot build the size probe, skipping the size budget"
endif

## gait-core ticks vs flygym's CPGNetwork.step (own venv), ratios in one run.
BENCH_GAIT_VENV := .venv-bench-gait
bench-gait:
	test -x $(BENCH_GAIT_VENV)/bin/python || python3 -m venv $(BENCH_GAIT_VENV)
	$(BENCH_GAIT_VENV)/bin/pip install -q flygym-gymnasium==1.3.2 networkx tqdm
	$(CARGO) bench -p gait-core --bench gait
	$(BENCH_GAIT_VENV)/bin/python benches/peers/flygym_cpg.py --criterion $(abspath $(or $(CARGO_TARGET_DIR),target))/criterion

## Equivalence with Nengo 4.1 (own venv): the escape network's mean MAE over
## seeds 0-9 must be within 10 % of Nengo's (benches/peers/snn_equiv.py).
## EQUIV_SEEDS=0-9, EQUIV_DISTS=nengo|uniform (uniform: the ablation).
.PHONY: equiv-snn
equiv-snn:
	test -x .venv-equiv-snn/bin/python || python3 -m venv .venv-equiv-snn
	.venv-equiv-snn/bin/python -m pip install -q "nengo==4.1.0" "scipy==1.17.1"
	$(CARGO) build --release -p snn --example escape_equiv
	python3 benches/peers/snn_equiv.py --python .venv-equiv-snn/bin/python --ours "$(CARGO) run --quiet --release -p snn --example escape_equiv --" --seeds $(or $(EQUIV_SEEDS),0-9) --dists $(or $(EQUIV_DISTS),nengo)

## Spiking escape network: Nengo 4.1 (own venv) and snn build and run the same
## network in one run (4 x 100 and 4 x 5000 neurons); prints the ratios.
.PHONY: bench-snn
bench-snn:
	test -x .venv-bench-snn/bin/python || python3 -m venv .venv-bench-snn
	.venv-bench-snn/bin/python -m pip install -q "nengo==4.1.0" scipy
	$(CARGO) build --release -p snn --example escape_bench
	python3 benches/peers/snn_ratios.py --python .venv-bench-snn/bin/python --ours "$(CARGO) run --quiet --release -p snn --example escape_bench --" $(if $(SNN_SIZES),--sizes $(SNN_SIZES))

## sim-rapier: the MCAP reader test on its own (make py-test also runs it), the
## MuJoCo peer benchmark and the 10-minute soak walk.
.PHONY: py-mcap-test bench-sim soak
.venv-mcap-test/.installed:
	$(PYTHON) -m venv .venv-mcap-test
	.venv-mcap-test/bin/python -m pip install -q pytest==9.2.0 mcap==1.6.0
	touch $@

py-mcap-test: .venv-mcap-test/.installed
	.venv-mcap-test/bin/python -m pytest tests/python/test_mcap.py -q -p no:cacheprovider

## MuJoCo beside rapier on the same URDF and the same closed loop: gait-core (the
## pyhexapod wheel, built into the bench venv) drives MuJoCo with its measured contacts.
.venv-bench-sim/.installed-closed-loop:
	$(PYTHON) -m venv .venv-bench-sim
	.venv-bench-sim/bin/python -m pip install -q --upgrade pip
	.venv-bench-sim/bin/python -m pip install -q mujoco==4.0.1 numpy==2.4.6 gymnasium==1.4.0 maturin==1.16.0
	touch $@

bench-sim: .venv-bench-sim/.installed-closed-loop
	$(CARGO) build --release --example walk
	PATH="$(abspath .venv-bench-sim)/bin:$$PATH" .venv-bench-sim/bin/python -m pip install -q --no-build-isolation --force-reinstall --no-deps ./crates/pyhexapod
	.venv-bench-sim/bin/python benches/peers/mujoco_sim.py --walk-bin $${CARGO_TARGET_DIR:-target}/release/examples/walk

soak:
	$(CARGO) run --release --example soak -- --minutes 10

## Firmware for the Cortex-M4F (QEMU mps2-an386): the release image and its
## flash / static RAM against the budgets (64 KiB, 16 KiB).
FW_TARGET_DIR = $(abspath $(or $(CARGO_TARGET_DIR),target))/firmware
FW_ELF = $(FW_TARGET_DIR)/$(THUMB)/release/hexapod-firmware
.PHONY: firmware qemu sitl
firmware:
	cd firmware && $(CARGO) fmt -- --check
	cd firmware && CARGO_TARGET_DIR=$(FW_TARGET_DIR) $(CARGO) clippy --release --target $(THUMB) -- -D warnings
	cd firmware && CARGO_TARGET_DIR=$(FW_TARGET_DIR) $(CARGO) build --release --target $(THUMB)
	python3 firmware/sizes.py $(FW_ELF)

## qemu-system-arm for the firmware-in-the-loop tests, installed when missing.
qemu:
	command -v qemu-system-arm >/dev/null || (apt-get update && apt-get install -y qemu-system-arm)

## 10 s tripod walk of the firmware on QEMU against the rapier robot: summary JSON.
sitl: firmware qemu
	$(CARGO) run --release --example sitl -- --seconds 10 --json --firmware $(FW_ELF)

## Mutation testing: cargo-mutants (installed when missing, with cargo-nextest
## as its test runner, .cargo/mutants.toml) on gait-core and qmaze, each
## mutant built and tested against its own package's tests. The
## whole run takes hours: SHARD=k/n runs slice k (0-based) of n of each
## package's mutants. Results in $(OUT)/mutants/<package>/mutants.out
## (caught.txt, missed.txt, unviable.txt, timeout.txt) and the score per slice
## of 40 (checks/mutants_slices.py; the slice's own score with SHARD); docs/testing.md.
MUTANTS_PACKAGES ?= gait-core qmaze
.PHONY: mutants
mutants:
	command -v cargo-mutants >/dev/null || $(CARGO) install cargo-mutants --version 27.1.0 --locked
	command -v cargo-nextest >/dev/null || $(CARGO) install cargo-nextest --version 0.9.148 --locked
	rc=0; for p in $(MUTANTS_PACKAGES); do \
	  mkdir -p $(OUT)/mutants/$$p; NEXTEST_PROFILE=mutants $(CARGO) mutants --package $$p $(if $(SHARD),--shard $(SHARD)) $(if $(JOBS),--jobs $(JOBS)) --output $(OUT)/mutants/$$p || rc=$$?; \
	  python3 checks/mutants_slices.py $(OUT)/mutants/$$p $(if $(SHARD),1,40) || rc=1; \
	done; exit $$rc

## Coverage-guided fuzzing with cargo-fuzz (nightly), not part of `make test`:
## each of FUZZ_TARGETS for FUZZ_SECONDS. Seeds in fuzz/corpus/<target>
## (committed), new inputs in the work corpus under the fuzz target dir
## (never committed), crashes in fuzz/artifacts/<target>; docs/testing.md.
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= maze_text urdf turn_csv servo_packet
FUZZ_DIR = $(abspath $(or $(CARGO_TARGET_DIR),fuzz/target))/fuzz
.PHONY: fuzz
fuzz:
	rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
	command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --version 0.13.2 --locked
	rc=0; for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t; \
	  dict=$$(test -f fuzz/dict/$$t.dict && echo -dict=dict/$$t.dict || true); \
	  (cd fuzz && $(CARGO) +nightly fuzz run --target-dir $(FUZZ_DIR)/build $$t $(FUZZ_DIR)/corpus/$$t corpus/$$t -- -max_total_time=$(FUZZ_SECONDS) $$dict) || rc=$$?; \
	done; exit $$rc
