#!/bin/sh
# Print the path of a CPython 3.11 interpreter for the virtual environment, or say
# exactly what to install. pybullet 3.2.7 (the emulator's physics) has wheels only up
# to CPython 3.11, and a current Ubuntu ships 3.12.
#   tools/find-python311.sh            -> /usr/bin/python3.11 (exit 0), or a message (exit 1)
# Looks at $PYTHON, python3.11, python3 and python on PATH, pyenv's versions, then uv:
# `uv python find 3.11`, and `uv python install 3.11` where uv is present.
is311() {
    "$1" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' >/dev/null 2>&1
}
for cand in "${PYTHON:-}" python3.11 python3 python; do
    [ -n "$cand" ] || continue
    path=$(command -v "$cand" 2>/dev/null) || continue
    if is311 "$path"; then echo "$path"; exit 0; fi
done
if command -v pyenv >/dev/null 2>&1; then
    for path in "$(pyenv root)"/versions/3.11*/bin/python3.11; do
        if [ -x "$path" ] && is311 "$path"; then echo "$path"; exit 0; fi
    done
fi
if command -v uv >/dev/null 2>&1; then
    path=$(uv python find 3.11 2>/dev/null)
    if [ -n "$path" ] && is311 "$path"; then echo "$path"; exit 0; fi
    echo "No Python 3.11 on this machine: installing one with uv (uv python install 3.11) ..." >&2
    if uv python install 3.11 >&2; then
        path=$(uv python find 3.11 2>/dev/null)
        if [ -n "$path" ] && is311 "$path"; then echo "$path"; exit 0; fi
    fi
    echo "uv could not install CPython 3.11 (offline?)." >&2
fi
cat >&2 <<'MSG'
No Python 3.11 found. The suite needs CPython 3.11: pybullet 3.2.7 (the emulator's
physics) has wheels only up to 3.11, and a current Ubuntu ships 3.12. Install one of:
  - uv (https://docs.astral.sh/uv/): make then installs 3.11 itself (uv python install 3.11)
  - Ubuntu/Debian: sudo add-apt-repository ppa:deadsnakes/ppa
                   sudo apt install python3.11 python3.11-venv
  - pyenv: pyenv install 3.11
or name one: make test PYTHON=/path/to/python3.11
MSG
exit 1
