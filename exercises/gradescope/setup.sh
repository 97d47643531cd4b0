#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image (docs/exercises.md, "Gradescope").
# The autograder zip is this repository with setup.sh and run_autograder at its top and a file `exercise` naming
# the exercise folder (e.g. 02-phong-specular); Gradescope unpacks it into $AUTOGRADER_ROOT/source.
#
# It installs Mesa's software OpenGL (EGL; OSMesa where the distribution still has it), a Python of at least 3.11
# with venv, and this repository into $AUTOGRADER_ROOT/venv, then grades the exercise's starter once so that its
# reference and mutant images are in $AUTOGRADER_ROOT/cache for every submission.
#   AUTOGRADER_ROOT        the autograder folder (default /autograder; a test passes a fake one)
#   SHADING_LAB_SKIP_APT=1 install no system packages (they are there already)
#   SHADING_LAB_DRY_RUN=1  print each command instead of running it
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
SOURCE="$ROOT/source"
VENV="$ROOT/venv"

run() {
  if [ -n "${SHADING_LAB_DRY_RUN:-}" ]; then
    printf 'would run:'; printf ' %q' "$@"; printf '\n'
  else
    "$@"
  fi
}

[ -f "$SOURCE/pyproject.toml" ] || { echo "setup.sh: $SOURCE holds no pyproject.toml: the zip must hold this repository at its top" >&2; exit 1; }

if [ -z "${SHADING_LAB_SKIP_APT:-}" ]; then
  export DEBIAN_FRONTEND=noninteractive
  run apt-get update -q
  run apt-get install -y -q --no-install-recommends libegl1 libegl-mesa0 libgl1-mesa-dri python3 python3-venv python3-pip
  # OSMesa is the fallback backend; Mesa 25.1 dropped it, so its absence is no error
  run apt-get install -y -q --no-install-recommends libosmesa6 || echo "setup.sh: note: no libosmesa6 here; EGL alone" >&2
fi

# The package needs Python 3.11 or newer: Ubuntu 22.04's python3 is 3.10, and it has python3.11 beside it.
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
  if command -v "$candidate" >/dev/null && "$candidate" -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null; then
    PYTHON=$(command -v "$candidate"); break
  fi
done
if [ -z "$PYTHON" ]; then
  [ -z "${SHADING_LAB_SKIP_APT:-}" ] || { echo "setup.sh: no Python 3.11 or newer, and SHADING_LAB_SKIP_APT forbids installing one" >&2; exit 1; }
  run apt-get install -y -q --no-install-recommends python3.11 python3.11-venv
  PYTHON=python3.11
fi

run "$PYTHON" -m venv "$VENV"
run "$VENV/bin/python" -m pip install -q --upgrade pip
run "$VENV/bin/python" -m pip install -q "$SOURCE"

# The exercise's references and mutant images, made once here, into the image: every student's run then starts
# from them instead of being a machine's cold first grade (docs/exercises.md, "Speed"). The starter fails every
# check, so grading it makes them all; run_autograder reads the same $AUTOGRADER_ROOT/cache.
if [ -f "$SOURCE/exercise" ]; then
  EXERCISE=$(tr -d '[:space:]' < "$SOURCE/exercise")
  if [ -f "$SOURCE/exercises/$EXERCISE/exercise.toml" ]; then
    run env SHADING_LAB_CACHE="$ROOT/cache" "$VENV/bin/shading-lab" check "$SOURCE/exercises/$EXERCISE" \
      "$SOURCE/exercises/$EXERCISE/starter" || true
  fi
fi
