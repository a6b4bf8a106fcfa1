# The two commands: `make play` and `make test`. Each does its own set-up first: the Debian packages
# (scripts/install-system-deps.sh, the one list), .venv with torch's CPU build (scripts/setup-venv.sh;
# TORCH=cuda for a CUDA build), then the editable install. Each long step prints a line when it starts
# and one when it ends, with its time.
VENV    ?= .venv
PY      := $(VENV)/bin/python
PIP     := $(VENV)/bin/pip
STAMP   := $(VENV)/.deps-stamp
JOBS    ?= $(shell nproc)
TIMED   := scripts/timed.sh
EXTRAS  ?= test
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)

.PHONY: all play test build system-deps venv ctest pytest lint bench clean

all: build

system-deps:
	@bash scripts/install-system-deps.sh

$(STAMP): pyproject.toml scripts/setup-venv.sh | system-deps
	@bash scripts/setup-venv.sh $(VENV)
	@touch $(STAMP)

venv: system-deps $(STAMP)

# Editable install: Python sources stay in python/baxter2048, the C++ build lives in build/ (incremental;
# pyproject's override). flock serialises concurrent builds that share build/. `make test` adds the ray
# extra (--backend ray and train-dqn --sweep are tested too).
build: venv
	@$(TIMED) "build: C++ core and editable install (build/), extras $(EXTRAS)" \
	  flock build.lock $(PIP) install -q --no-build-isolation -e '.[$(EXTRAS)]'

ctest: build
	$(VENV)/bin/ctest --test-dir build --output-on-failure -j $(JOBS)

pytest: EXTRAS = test,ray
pytest: build
	$(PY) -m pytest -q

lint: venv
	$(VENV)/bin/ruff check python tests benchmarks scripts

test: EXTRAS = test,ray
test: build
	$(VENV)/bin/ruff check python tests benchmarks scripts
	@$(TIMED) "ctest" $(VENV)/bin/ctest --test-dir build --output-on-failure -j $(JOBS)
	@$(TIMED) "pytest" $(PY) -m pytest -q

# One end-to-end robot game with the shipped DQN; video and JSON record in runs/.
play: build
	@mkdir -p runs
	@$(TIMED) "play" $(VENV)/bin/baxter2048 play --agent dqn --seed 0 --video runs/play.mp4 --json runs/play.json

bench: build
	$(VENV)/bin/baxter2048 bench all --json benchmarks/latest.json

clean:
	rm -rf build
