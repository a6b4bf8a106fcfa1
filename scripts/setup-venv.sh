#!/usr/bin/env bash
# The Python side of `make`'s set-up: VENV (default .venv) with a working pip, torch, and the build and
# test tools. A VENV that a failed `python3 -m venv` left half-made (a python but no pip) is removed and
# made again. torch is the pyproject.toml pin, as:
#   TORCH=cpu  (default) the CPU build (VERSION+cpu): from the wheels pip is configured with (its
#              find-links or indexes) if they hold it, else from PyTorch's CPU wheel index
#              (TORCH_CPU_INDEX), with a timeout and two retries, so that it never hangs.
#   TORCH=cuda the build the default index gives (on PyPI for Linux: CUDA, several GB).
set -euo pipefail
VENV=${1:-.venv}
TORCH=${TORCH:-cpu}
TORCH_CPU_INDEX=${TORCH_CPU_INDEX:-https://download.pytorch.org/whl/cpu}
here=$(cd "$(dirname "$0")" && pwd)
timed="$here/timed.sh"
torch_pin=$(grep -oE '"torch==[^"]+"' "$here/../pyproject.toml" | tr -d '"')
[ -n "$torch_pin" ] || { echo "setup-venv: no torch==VERSION pin found in pyproject.toml" >&2; exit 2; }
PY="$VENV/bin/python"

if [ -e "$VENV" ] && ! "$PY" -m pip --version >/dev/null 2>&1; then
  echo "setup-venv: $VENV is half-made ($PY -m pip does not run; a failed python3 -m venv leaves it so): making it again"
  rm -rf "$VENV"
fi
if [ ! -e "$VENV" ]; then
  if ! "$timed" "setup-venv: python3 -m venv $VENV" python3 -m venv "$VENV"; then
    rm -rf "$VENV"
    echo "setup-venv: python3 -m venv failed; scripts/install-system-deps.sh installs python3-venv" >&2
    exit 1
  fi
fi
PIP=("$PY" -m pip)  # always the venv's pip, also through timed.sh

"$timed" "setup-venv: pip upgrade" "${PIP[@]}" install -q --upgrade pip
case "$TORCH" in
  cpu)
    # Asked for by its local version (+cpu), which no index but PyTorch's own holds: a wheel pip has
    # locally (find-links, a local index) is found at once, and nothing else is ever taken.
    if "$PY" -c "import sys, torch; sys.exit(torch.__version__ != '${torch_pin#torch==}+cpu')" 2>/dev/null; then
      echo "setup-venv: ${torch_pin}+cpu already installed"
    elif "$timed" "setup-venv: ${torch_pin}+cpu from the wheels pip is configured with" \
        "${PIP[@]}" install -q "${torch_pin}+cpu" 2>/dev/null; then
      :
    else
      "$timed" "setup-venv: ${torch_pin}+cpu from $TORCH_CPU_INDEX" \
        "${PIP[@]}" install -q --timeout 30 --retries 2 --index-url "$TORCH_CPU_INDEX" "${torch_pin}+cpu"
    fi
    ;;
  cuda) "$timed" "setup-venv: $torch_pin from the default index" "${PIP[@]}" install -q "$torch_pin" ;;
  *) echo "setup-venv: TORCH must be cpu or cuda, got '$TORCH'" >&2; exit 2 ;;
esac
"$timed" "setup-venv: build and test tools" "${PIP[@]}" install -q scikit-build-core pybind11 ninja cmake pytest hypothesis ruff
"$PY" -W ignore -c "import torch; print('setup-venv: torch', torch.__version__, 'CUDA' if torch.version.cuda else 'CPU build')"
