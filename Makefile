# Every target does its own set-up on a fresh Debian machine.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
APT_PACKAGES := libeigen3-dev libompl-dev doctest-dev \
                libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
SCENARIO ?= scenarios/paper_case2.toml
JOBS ?= 2

READMEGIF := docs/images/paper_case2_flight.gif

.PHONY: readme-gif run test test-cpp test-python test-no-ompl lint format stubs docs deps venv install bench clean

run: install
	$(VENV)/bin/mccd run $(SCENARIO) --out out/$(notdir $(basename $(SCENARIO)))

test: test-cpp test-python

# The README's animation: make run's flight.gif, smaller (6 fps, 8 s, 60 dpi: about 0.45 MB).
readme-gif: SCENARIO := scenarios/paper_case2.toml
readme-gif: run
	$(VENV)/bin/mccd animate out/paper_case2 --out $(READMEGIF) --fps 6 --length 8 --dpi 60

deps:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

venv: deps $(PY)
	$(PY) -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.12" "cmake>=3.18" ninja

install: venv
	$(PY) -m pip install -q --no-build-isolation ".[test,dev]"

test-cpp: venv
	$(VENV)/bin/cmake -S . -B build/cpp -G Ninja -DMCCD_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release
	$(VENV)/bin/cmake --build build/cpp -j $(JOBS)
	cd build/cpp && ../../$(VENV)/bin/ctest --output-on-failure

test-no-ompl: venv
	$(VENV)/bin/cmake -S . -B build/cpp-no-ompl -G Ninja -DMCCD_WITH_OMPL=OFF -DMCCD_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release
	$(VENV)/bin/cmake --build build/cpp-no-ompl -j $(JOBS)
	cd build/cpp-no-ompl && ../../$(VENV)/bin/ctest --output-on-failure

test-python: install
	$(PY) -m pytest -q

# Sources the formatters and linters own: every tracked Python and C++ file.
PY_SOURCES := python tests benchmarks bindings
CXX_FILES := git ls-files '*.cpp' '*.hpp'

lint: install
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)
	@echo "clang-format --dry-run -Werror: $$($(CXX_FILES) | wc -l) files"
	@$(CXX_FILES) | xargs $(VENV)/bin/clang-format --dry-run -Werror
	$(PY) bindings/stubgen.py --check
	$(PY) -m mccd.schema_docs --check
	$(VENV)/bin/mypy

# The typed stubs of mccd._core, from the installed module (commit the result).
stubs: install
	$(PY) bindings/stubgen.py

# The scenario field tables of docs/scenario-format.md, from the pydantic model (commit the result).
docs: install
	$(PY) -m mccd.schema_docs

format: install
	$(VENV)/bin/ruff check --fix $(PY_SOURCES)
	$(VENV)/bin/ruff format $(PY_SOURCES)
	$(CXX_FILES) | xargs $(VENV)/bin/clang-format -i

bench: install
	$(PY) benchmarks/bench_step_check.py

clean:
	rm -rf build
