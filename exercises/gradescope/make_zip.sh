#!/usr/bin/env bash
# Build the zip to upload as a Gradescope programming assignment's autograder, for one exercise:
#   exercises/gradescope/make_zip.sh 02-phong-specular [autograder-02-phong-specular.zip]
# It holds the repository's tracked files (git ls-files), with setup.sh and run_autograder at its top and a file
# `exercise` naming the exercise, which is what run_autograder reads.
set -euo pipefail
EXERCISE="${1:?usage: make_zip.sh EXERCISE [OUT.zip]}"
OUT="${2:-autograder-$EXERCISE.zip}"
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac
cd "$(dirname "$0")/../.."
[ -f "exercises/$EXERCISE/exercise.toml" ] || { echo "make_zip.sh: exercises/$EXERCISE/exercise.toml does not exist" >&2; exit 2; }
git ls-files -z | EXERCISE="$EXERCISE" OUT="$OUT" python3 -c '
import os, sys, zipfile
names = [n for n in sys.stdin.read().split("\0") if n and os.path.isfile(n)]
with zipfile.ZipFile(os.environ["OUT"] + ".tmp", "w", zipfile.ZIP_DEFLATED) as z:
    for n in names:
        z.write(n, n)
    for top in ("setup.sh", "run_autograder"):
        info = zipfile.ZipInfo(top)
        info.external_attr = 0o100755 << 16
        with open("exercises/gradescope/" + top, "rb") as f:
            z.writestr(info, f.read())
    z.writestr("exercise", os.environ["EXERCISE"] + "\n")
os.replace(os.environ["OUT"] + ".tmp", os.environ["OUT"])
print("wrote", os.environ["OUT"])'
