# pysed: the two commands are `make demo` and `make test` (see README.md). Both install what they
# need: missing Debian packages (apt-get; sudo when not root), a .venv with the Python packages,
# the C++ build, the Python package.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

VENV ?= .venv
PY := $(VENV)/bin/python
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
BUILD := build/cpp
APT_PACKAGES := build-essential cmake ninja-build pkg-config python3 python3-dev python3-venv \
                libeigen3-dev libsundials-dev libhdf5-dev catch2 chromium doxygen
PY_PACKAGES := "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.22" "h5py>=3.6" \
               "matplotlib>=3.5" "tqdm>=4.60" "xarray>=2023.1" "pytest>=7" \
               "dask[distributed]>=2023.1" "h5netcdf>=1.1" "sphinx>=7" "breathe>=4.35" "myst-parser>=2"

.PHONY: help deps venv cpp python test test-cpp test-python demo bench bench-accuracy validate keep docs stubs clean

help:
	@echo "make demo   - the default scene (paper-water, Shields 0.3): demo/out.h5, demo/summary.png"
	@echo "make test   - the whole test suite (C++ ctest + pytest)"
	@echo "make bench  - throughput (bare kernel, reference scenes), scaling, the cost of each physics, time to solution (bench/)"
	@echo "make bench-accuracy - accuracy against cost of the numerical settings (hours; resumable) into bench/results/ (summaries meant to be committed)"
	@echo "make validate - the full validation suite (paper-size runs, hours; resumable) into report/"
	@echo "make keep   - before a session ends: carry the long runs' unfinished points into their committed folders"
	@echo "make docs   - the documentation (Sphinx + Doxygen/Breathe, warnings are errors) into docs/_build/html"

deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -qq; \
	  $$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(VENV)/.installed: Makefile | deps
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(PY_PACKAGES)
	touch $@

venv: $(VENV)/.installed

cpp: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=$(CURDIR)/build/install
	cmake --build $(BUILD) -j $(JOBS)
	cmake --install $(BUILD) > /dev/null

python: venv
	$(PY) -m pip install -q --no-build-isolation .

test-cpp: cpp
	cd $(BUILD) && OMP_WAIT_POLICY=PASSIVE ctest --output-on-failure --no-tests=error -j $(JOBS)

test-python: python cpp
	$(VENV)/bin/pytest -q

test: test-cpp test-python

demo: python
	$(VENV)/bin/pysed demo

bench: python
	$(PY) bench/throughput.py
	$(PY) bench/scenes.py
	$(PY) bench/scaling.py
	$(PY) bench/switches.py
	$(PY) bench/time_to_solution.py --preset paper-water --shields 0.3 --size paper --rtol 0.05
	$(PY) bench/time_to_solution.py --preset paper-air --shields 0.01 --size paper --rtol 0.05

# The documentation: Doxygen XML of the headers, then Sphinx (warnings are errors). make test
# builds it too and runs the docs' examples (docs/examples/; tests/python/test_docs.py).
docs: python
	mkdir -p docs/_build/doxygen
	cd docs && doxygen Doxyfile
	$(VENV)/bin/sphinx-build -E -W --keep-going -q -b html docs docs/_build/html
	@echo "docs/_build/html/index.html"

# Accuracy against cost (hours on 2 cores; rerun to resume): bench/results/accuracy*/ (commit the
# summaries: a later session goes on from them)
ACCURACY_WATER = --until 1500 -o bench/results/accuracy
ACCURACY_AIR = --preset paper-air --shields 0.05 -o bench/results/accuracy-air
bench-accuracy: python
	$(PY) bench/accuracy.py $(ACCURACY_WATER)
	$(PY) bench/accuracy.py $(ACCURACY_AIR)

# The full validation suite (the quick one runs inside make test); rerun to resume.
validate: python cpp
	cd $(BUILD) && OMP_WAIT_POLICY=PASSIVE tests/cpp/sed_tests "[slow]"
	$(VENV)/bin/pysed validate --full -o report

# Before a session (and its machine) ends: the long runs' finished points digested and their
# unfinished ones carried (checkpoints, a few MB each) into the folders meant to be committed
# (validation/results/full, bench/results/accuracy*/runs/in-progress), and the accuracy sweeps'
# interim tables (--report); runs nothing, safe while they run. Then: git add validation/results
# bench/results && git commit
$(VENV)/bin/pysed: | venv
	$(PY) -m pip install -q --no-build-isolation .

keep: $(VENV)/bin/pysed
	$(VENV)/bin/pysed validate --full -o report --keep
	if [ -d bench/results/accuracy/runs ]; then $(PY) bench/accuracy.py $(ACCURACY_WATER) --keep && \
	  $(PY) bench/accuracy.py $(ACCURACY_WATER) --report > /dev/null; fi
	if [ -d bench/results/accuracy-air/runs ]; then $(PY) bench/accuracy.py $(ACCURACY_AIR) --keep && \
	  $(PY) bench/accuracy.py $(ACCURACY_AIR) --report > /dev/null; fi

# Regenerates the type stubs of the extension (pysed/_core.pyi) after a binding change.
stubs: python
	$(PY) -m pip install -q pybind11-stubgen
	cd build && ../$(VENV)/bin/pybind11-stubgen pysed._core -o stubs
	( echo "# Generated by pybind11-stubgen (make stubs); do not edit by hand."; cat build/stubs/pysed/_core.pyi ) > pysed/_core.pyi

clean:
	rm -rf build
