#!/usr/bin/env bash
# Set up everything lanegame needs, idempotently: a project-local Python virtual
# environment (.venv) holding the pinned SUMO packages from PyPI. Safe to run again;
# it does nothing when the environment already matches scripts/requirements.txt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
req="$root/scripts/requirements.txt"
python="${LANEGAME_PYTHON:-python3}"

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found; install Rust (https://rustup.rs) and run this again" >&2
  exit 1
fi
if ! command -v "$python" >/dev/null 2>&1; then
  echo "setup: '$python' not found; install Python 3 (3.9 or newer) or set LANEGAME_PYTHON" >&2
  exit 1
fi

# The live-view test (tests/sumo_gui.rs) runs sumo-gui under a virtual display: Debian's xvfb,
# installed here as root (or through passwordless sudo); otherwise a warning says so.
if ! command -v xvfb-run >/dev/null 2>&1; then
  root_cmd=()
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then root_cmd=(sudo -n); else root_cmd=(none); fi
  fi
  if command -v apt-get >/dev/null 2>&1 && [ "${root_cmd[*]:-}" != none ]; then
    echo "setup: installing Debian's xvfb (a virtual display for the sumo-gui test)"
    apt=("${root_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -y -qq)
    "${apt[@]}" install xvfb >/dev/null 2>&1 || { "${apt[@]}" update >/dev/null 2>&1 && "${apt[@]}" install xvfb >/dev/null 2>&1; } \
      || echo "setup: warning: could not install xvfb; tests/sumo_gui.rs needs it (apt-get install xvfb)" >&2
  else
    echo "setup: warning: xvfb-run not found; tests/sumo_gui.rs needs it (Debian: apt-get install xvfb, as root)" >&2
  fi
fi

# .venv/sumo-home: a link to the installed SUMO (its SUMO_HOME), so that files such as
# experiments/scenarios/sumo-game-ramp.toml can name SUMO's own networks by a fixed path.
link_sumo_home() {
  [ -e "$venv/sumo-home" ] && return 0
  local home
  home="$("$venv/bin/python" -c 'import os, sumo; print(os.path.dirname(sumo.__file__))')"
  ln -sfn "$home" "$venv/sumo-home"
}

# The Python package `lanegame` (python/, pyproject.toml), built from this checkout and
# installed into .venv; cargo rebuilds only what changed. Its own target folder keeps its
# build (no embedded interpreter, no libpython) apart from the binary's.
install_package() {
  local log="$root/target/python/maturin.log"
  mkdir -p "$root/target/python"
  ( cd "$root" && VIRTUAL_ENV="$venv" CARGO_TARGET_DIR="$root/target/python" \
      "$venv/bin/maturin" develop --release >"$log" 2>&1 ) \
    || { cat "$log" >&2; echo "setup: building the Python package failed (maturin develop; log above, in $log)" >&2; exit 1; }
}

stamp="$venv/.lanegame-requirements"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
  link_sumo_home
  install_package
  exit 0
fi

if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating $venv with $("$python" -c 'import sys; print(sys.executable, sys.version.split()[0])')"
  "$python" -m venv "$venv"
fi
# The embedded interpreter needs a shared libpython next to the one the venv runs.
if ! "$venv/bin/python" -c 'import sysconfig,sys; sys.exit(0 if sysconfig.get_config_var("Py_ENABLE_SHARED") else 1)'; then
  echo "setup: $("$venv/bin/python" -c 'import sys;print(sys.executable)') was built without a shared libpython;" \
       "pyo3 cannot embed it. Point LANEGAME_PYTHON at a Python built with --enable-shared and remove .venv" >&2
  exit 1
fi
echo "setup: installing pinned SUMO and the Python tools into $venv (this downloads about 300 MB once)"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req"
cp "$req" "$stamp"
rm -f "$venv/sumo-home"
link_sumo_home
echo "setup: building the Python package lanegame into $venv"
install_package
echo "setup: done ($("$venv/bin/python" -c 'import libsumo; print(libsumo.getVersion()[1])'))"
