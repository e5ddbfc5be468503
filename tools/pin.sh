#!/usr/bin/env bash
# Moves the pins of constraints.txt: installs the test, peer, viewer and plot extras at their
# newest versions into a fresh venv, then writes what was installed (kinchain excepted) to
# constraints.txt. Run from the repository root, then run the whole suite against the new pins
# (`bash .ci/run`) and commit constraints.txt only if it passes.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(mktemp -d)
trap 'rm -rf "$venv"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check ".[test,bench,viewer,plot]"
{
    echo "# The versions of the test, lint, peer and viewer tools (and what they pull in) that"
    echo "# the suite is known to pass with. Used as pip constraints by the README's test command"
    echo "# and .ci/run; kinchain's own requirements stay ranges (pyproject.toml)."
    echo "# Move the pins with tools/pin.sh (see docs/contributing.md)."
    "$venv/bin/python" -m pip freeze --exclude kinchain
} > constraints.txt
echo "constraints.txt: $(grep -vc '^#' constraints.txt) pins"
