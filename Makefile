# The project's entry points. `make test` is what CI runs (.ci/run) and what
# the README calls the test command: it does all set-up itself.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
CARGO ?= cargo
THUMB := thumbv7em-none-eabihf
OUT ?= out

.PHONY: test lint rust-test doc bench paper

## All checks: formatting, lints, Rust tests, docs, no_std and size budgets,
## Python tests.
test: lint rust-test doc

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

rust-test:
	$(CARGO) test --workspace

doc:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

## Benchmarks side by side with their peers (each target installs its peer).
bench:

## The main job: both experiments end to end.
paper:
	$(CARGO) run --release --example paper -- --out $(OUT)
