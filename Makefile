# GpsIns: the FMU, the paper study and every test.
#   make demo   set up, build the FMU, fly the route, run the study, write report/
#   make test   every test (Rust and Python) and the linters
#   make fmu    target/fmu/gpsins.fmu
#   make bench  benchmarks
#   make bench-instructions  instructions per step under callgrind (needs valgrind)
#   make cosim  the system co-simulation: aircraft/sensor/guidance FMUs, SSP, GpsIns in the loop
#   make mutants  mutation testing of the navigation core (slow, see README)

SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAGE := target/fmu/staging
FMU := target/fmu/gpsins.fmu
export PATH := $(HOME)/.cargo/bin:$(PATH)

.PHONY: all venv fmu demo cosim test test-rust test-python lint bench bench-instructions clean mutants

all: fmu

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

venv: $(VENV)/.installed

fmu:
	cargo build --release --locked -p gpsins -p model-description
	rm -rf $(STAGE) && mkdir -p $(STAGE)/binaries/linux64
	target/release/model-description $(STAGE)
	cp target/release/libgpsins.so $(STAGE)/binaries/linux64/gpsins.so
	rm -f $(FMU)
	cd $(STAGE) && python3 -m zipfile -c ../gpsins.fmu modelDescription.xml binaries documentation
	@echo "wrote $(FMU)"

demo: venv fmu
	$(PY) -m harness study --fmu $(FMU) --out report
	$(PY) -m harness replay data/walk_0827 --fmu $(FMU) --out report --outside auto

cosim: venv fmu
	$(PY) -m harness cosim --fmu $(FMU) --out report/cosim

lint: venv
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --locked -- -D warnings
	$(VENV)/bin/ruff check harness tests
	$(VENV)/bin/ruff format --check harness tests

test-rust: fmu
	GPSINS_SO=$(CURDIR)/$(STAGE)/binaries/linux64/gpsins.so cargo nextest run --workspace --release --locked --no-fail-fast

test-python: venv fmu
	GPSINS_FMU=$(CURDIR)/$(FMU) $(PY) -m pytest -q

test: lint test-rust test-python

bench: venv fmu
	cargo bench -p gpsins
	GPSINS_SO=$(CURDIR)/$(STAGE)/binaries/linux64/gpsins.so cargo bench -p fmu-tests --bench fmi2_step
	GPSINS_SO=$(CURDIR)/$(STAGE)/binaries/linux64/gpsins.so cargo bench -p fmu-tests --bench master_pattern
	$(PY) -m harness bench --fmu $(FMU)

# Instructions per step of the master's pattern under callgrind (needs valgrind), GpsIns against
# the yardstick: the speed figures the machine's noise does not move.
bench-instructions: fmu
	python3 tests/benches/instructions.py

clean:
	rm -rf target report .cache

# Mutation testing of the navigation core (cargo-mutants, settings in .cargo/mutants.toml,
# equivalent mutants in mutants/equivalent.md). Hours on two cores: not part of `make test` or CI.
# MUTANTS_FILES narrows it, e.g. MUTANTS_FILES="--file fmu/src/filter/ekf.rs"; MUTANTS_ARGS adds options.
MUTANTS_FILES := $(foreach d,ins measure filter earth attitude gnss navigator navigator/aiding,--file 'fmu/src/$(d)/*.rs')
mutants:
	cargo mutants --package gpsins -j 2 $(MUTANTS_FILES) $(MUTANTS_ARGS)
