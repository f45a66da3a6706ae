# Every target does its own set-up on a fresh Debian machine.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
# libboost-dev and libgmp-dev: the certifier's exact arithmetic; chromium and chromium-driver: the browser
# tests of report.html and flight.html (tests/python/test_browser.py).
APT_PACKAGES := libeigen3-dev libompl-dev doctest-dev ccache libboost-dev libgmp-dev \
                libboost-serialization-dev libboost-filesystem-dev libboost-system-dev \
                chromium chromium-driver
SCENARIO ?= scenarios/paper_case2.toml
JOBS ?= 2
# One compiler for every build (make's CXX: g++ unless set): CMake alone would pick c++ and pip's
# scikit-build-core build g++, and ccache shares objects only between builds that name the same one.
export CXX

READMEGIF := docs/images/paper_case2_flight.gif

.PHONY: readme-gif run test test-cpp test-python test-long test-no-ompl test-sanitize fuzz lint format stubs docs deps venv install bench clean

run: install
	$(VENV)/bin/mccd run $(SCENARIO) --out out/$(notdir $(basename $(SCENARIO)))

test: test-cpp test-python

# The README's animation: make run's flight.gif, smaller (6 fps, 8 s, 60 dpi: about 0.53 MB).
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
	cd build/cpp && ../../$(VENV)/bin/ctest --output-on-failure -j $(JOBS)

# The build without OMPL and its OMPL-unavailable paths; the brute-force differential A* tests (the
# same code with or without OMPL, most of the suite's time) run in test-cpp only.
test-no-ompl: venv
	$(VENV)/bin/cmake -S . -B build/cpp-no-ompl -G Ninja -DMCCD_WITH_OMPL=OFF -DMCCD_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release
	$(VENV)/bin/cmake --build build/cpp-no-ompl -j $(JOBS)
	cd build/cpp-no-ompl && ../../$(VENV)/bin/ctest --output-on-failure -j $(JOBS) -E brute-force

# pytest-xdist: JOBS worker processes (the suite is single-threaded, one test at a time per worker);
# loadgroup keeps the tests of an xdist_group on one worker (the browser tests share their runs and browser).
test-python: install
	$(PY) -m pytest -q -n $(JOBS) --dist loadgroup

# The long suite (docs/testing.md#long-suite), on demand: MCCD_LONG=1 makes the randomised suites
# bigger: 10^6 adversarial certifier steps against the exact oracle, and the A* differential test
# on 1,050 brute-forced instances instead of 210.
test-long: install
	$(VENV)/bin/cmake -S . -B build/cpp -G Ninja -DMCCD_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release
	$(VENV)/bin/cmake --build build/cpp -j $(JOBS)
	cd build/cpp && MCCD_LONG=1 ../../$(VENV)/bin/ctest --output-on-failure -R brute-force
	MCCD_LONG=1 $(PY) -m pytest -q tests/python/test_certifier_adversarial.py

# ASan + UBSan (docs/testing.md#sanitizers): one CMake build in build/sanitize makes both the C++ tests and
# the module mccd._core; the Python suite then runs against python/mccd plus that module, staged in
# build/sanitize/site and put first on PYTHONPATH (the .venv install is not touched). -O1 without NDEBUG:
# Eigen's bounds asserts stay on. -g1: line tables only, enough for the reports' stack traces and about
# 30 % quicker to compile than -g. Any UB report fails the run (-fno-sanitize-recover, halt_on_error).
SAN_DIR := build/sanitize
SAN_SITE := $(SAN_DIR)/site
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under ASan, Eigen switches to its own offset-pointer aligned malloc,
# while the (unsanitized) libompl frees Eigen buffers with plain free: the two would disagree on the
# same template instances (ASan: bad-free in ompl::ProlateHyperspheroid). glibc's malloc is 16-byte
# aligned on LP64, all that Eigen needs here (no AVX), so both use plain malloc/free.
SAN_FLAGS := -O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined \
  -DEIGEN_MALLOC_ALREADY_ALIGNED=1
SAN_UBSAN := UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# CPython's allocations are not freed at exit, so leak reports under Python would be noise; the C++ tests keep them.
# libstdc++ is preloaded too: python is not linked to it, and ASan's __cxa_throw interceptor must find it at
# start-up (otherwise the first C++ exception aborts with "CHECK failed ... real___cxa_throw"). Reports go to
# files (pytest's fd capture would swallow the output of a process the sanitizer ends), printed afterwards.
SAN_REPORTS := $(SAN_DIR)/reports
SAN_PYENV := MCCD_SANITIZED=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$(abspath $(SAN_REPORTS))/ubsan \
  ASAN_OPTIONS=detect_leaks=0:log_path=$(abspath $(SAN_REPORTS))/asan \
  LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libstdc++.so)" PYTHONPATH=$(SAN_SITE)
# The Python tests of the compiled paths: core numerics and bad input, safety, planning (A* and OMPL),
# simulation, plan/scenario readers and the CLI commands that drive them. Left out: rendering, animation,
# export formats, docs and stubs, which run no more C++ than these and dominate the time (matplotlib under ASan).
# ctest selection, e.g. SAN_CTEST_ARGS='-E brute-force' (the brute-force differential A* tests are the slowest under ASan).
SAN_CTEST_ARGS ?=
SAN_PYTESTS ?= tests/python/test_core_bad_input.py tests/python/test_core_deformation.py \
  tests/python/test_core_safety.py tests/python/test_core_sim.py tests/python/test_errors.py \
  tests/python/test_planning.py tests/python/test_ompl_planning.py tests/python/test_simulation.py \
  tests/python/test_scenario.py tests/python/test_plan_io.py tests/python/test_verify.py \
  tests/python/test_audit.py tests/python/test_layout.py tests/python/test_timing.py \
  tests/python/test_cli.py tests/python/test_interrupt.py

test-sanitize: venv
	$(VENV)/bin/cmake -S . -B $(SAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(SAN_FLAGS)" -DMCCD_BUILD_TESTS=ON -DMCCD_BUILD_PYTHON=ON \
	  -DPython_EXECUTABLE=$(abspath $(PY)) -Dpybind11_DIR=$$($(PY) -m pybind11 --cmakedir)
	$(VENV)/bin/cmake --build $(SAN_DIR) -j $(JOBS)
	cd $(SAN_DIR) && $(SAN_UBSAN) ../../$(VENV)/bin/ctest --output-on-failure -j $(JOBS) $(SAN_CTEST_ARGS)
	rm -rf $(SAN_SITE) && mkdir -p $(SAN_SITE) && cp -r python/mccd $(SAN_SITE)/ && cp $(SAN_DIR)/bindings/_core*.so $(SAN_SITE)/mccd/
	$(SAN_PYENV) $(PY) -c "import mccd, sys; sys.exit(0 if mccd.__file__.startswith('$(abspath $(SAN_SITE))') else 'not the sanitized module: ' + mccd.__file__)"
	rm -rf $(SAN_REPORTS) && mkdir -p $(SAN_REPORTS)
	$(SAN_PYENV) $(PY) -m pytest -q -n $(JOBS) -p no:cacheprovider $(SAN_PYTESTS) || { cat $(SAN_REPORTS)/* 2>/dev/null; exit 1; }
	@if ls $(SAN_REPORTS)/* >/dev/null 2>&1; then cat $(SAN_REPORTS)/*; exit 1; fi

# atheris fuzz targets (tests/fuzz/, docs/testing.md#fuzzing), FUZZ_SECONDS each, against the .venv install;
# atheris comes from the package's fuzz extra (its pin, read from pyproject.toml, without rebuilding the package).
FUZZ_SECONDS ?= 60
fuzz: install
	$(PY) -c "import tomllib; print(*tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['fuzz'])" \
	  | xargs $(PY) -m pip install -q
	$(PY) tests/fuzz/run.py --seconds $(FUZZ_SECONDS)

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
