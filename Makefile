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
                libeigen3-dev libsundials-dev libhdf5-dev catch2
PY_PACKAGES := "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.22" "h5py>=3.6" \
               "matplotlib>=3.5" "tqdm>=4.60" "pytest>=7"

.PHONY: help deps venv cpp python test test-cpp test-python demo bench clean

help:
	@echo "make demo   - settle a small bed, shear it, print what was measured"
	@echo "make test   - the whole test suite (C++ ctest + pytest)"
	@echo "make bench  - core throughput on the paper's reference bed (bench/throughput.py)"

deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -qq; \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(VENV)/.installed: | deps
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
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-python: python cpp
	$(VENV)/bin/pytest -q

test: test-cpp test-python

demo: python
	$(VENV)/bin/pysed demo

bench: python
	$(PY) bench/throughput.py

clean:
	rm -rf build
