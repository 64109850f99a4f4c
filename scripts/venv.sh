#!/usr/bin/env bash
# Creates .venv (python3 -m venv) and installs requirements.txt into it: the project itself
# (pyproject.toml, editable: the `dct` command, python/dct importable without PYTHONPATH) with its
# extras, and the test tools. Idempotent: when the venv exists, works and was made from the same
# requirements.txt, pyproject.toml and Python, it does nothing.
# Usage: scripts/venv.sh            (prints nothing on success)
set -euo pipefail
cd "$(dirname "$0")/.."

venv=.venv
python=${PYTHON:-python3}
stamp="$venv/.dct-fmu-requirements"

if ! command -v "$python" >/dev/null 2>&1; then
    echo "venv.sh: $python not found; install Python 3.9 or newer" >&2
    exit 1
fi
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 9))'; then
    echo "venv.sh: Python 3.9 or newer is needed, found $("$python" --version 2>&1)" >&2
    exit 1
fi

# What the venv must match: the requirements and the interpreter it was made from.
want="$("$python" -c 'import sys; print(sys.version)' | head -n1) $(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)"
if [[ -f $stamp && "$(cat "$stamp")" == "$want" ]] && "$venv/bin/python" -c '' >/dev/null 2>&1; then
    exit 0
fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT
if [[ ! -x $venv/bin/python ]] || ! "$venv/bin/python" -c '' >/dev/null 2>&1 \
    || [[ "$("$venv/bin/python" -c 'import sys; print(sys.version)' | head -n1)" != "${want% *}" ]]; then
    rm -rf "$venv"
    if ! "$python" -m venv "$venv" >"$log" 2>&1; then
        cat "$log" >&2
        echo "venv.sh: '$python -m venv' failed (on Debian/Ubuntu: apt-get install python3-venv)" >&2
        exit 1
    fi
fi
if ! "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
    -r requirements.txt >"$log" 2>&1; then
    cat "$log" >&2
    echo "venv.sh: installing requirements.txt (and the project, pyproject.toml) into $venv failed (see above)" >&2
    exit 1
fi
echo "$want" >"$stamp"
