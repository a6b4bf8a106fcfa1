# The two commands: `make play` and `make test`. Each does its own set-up first.
VENV    ?= .venv
PY      := $(VENV)/bin/python
PIP     := $(VENV)/bin/pip
STAMP   := $(VENV)/.deps-stamp
JOBS    ?= $(shell nproc)
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)

.PHONY: all play test build system-deps venv ctest pytest lint bench clean

all: build

system-deps:
	@bash scripts/install-system-deps.sh

$(STAMP): pyproject.toml | system-deps
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q torch==2.13.0
	$(PIP) install -q scikit-build-core pybind11 ninja cmake pytest hypothesis ruff
	@touch $(STAMP)

venv: system-deps $(STAMP)

# Editable install: Python sources stay in python/baxter2048, the C++ build lives in build/ (incremental).
# flock serialises concurrent builds that share build/.
build: venv
	flock build.lock $(PIP) install -q --no-build-isolation -e '.[test]'

ctest: build
	$(VENV)/bin/ctest --test-dir build --output-on-failure -j $(JOBS)

pytest: build
	$(PY) -m pytest -q

lint: venv
	$(VENV)/bin/ruff check python tests benchmarks scripts

test: build
	$(VENV)/bin/ruff check python tests benchmarks scripts
	$(VENV)/bin/ctest --test-dir build --output-on-failure -j $(JOBS)
	$(PY) -m pytest -q

# One end-to-end robot game with the shipped DQN; video and JSON record in runs/.
play: build
	@mkdir -p runs
	$(VENV)/bin/baxter2048 play --agent dqn --seed 0 --video runs/play.mp4 --json runs/play.json

bench: build
	$(VENV)/bin/baxter2048 bench all --json benchmarks/latest.json

clean:
	rm -rf build
