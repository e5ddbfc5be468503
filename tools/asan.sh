#!/usr/bin/env bash
# Build the C kernels with AddressSanitizer (and UBSan) in a scratch copy of the working tree
# and run the test suite against them: tools/asan.sh [pytest arguments], e.g. -k fk.
#
# The copy holds the files git tracks or would track (untracked, not ignored), so the tests
# that start `python -m kinchain` in a subprocess load the sanitized build too; the checkout
# itself is not touched. KINCHAIN_ASAN_DIR names the copy (default: a new temporary folder,
# removed at the end unless KINCHAIN_ASAN_KEEP=1).
#
# The sanitizer runtime must be loaded before the interpreter (LD_PRELOAD), and libstdc++
# with it: otherwise a C++ exception thrown by another extension (matplotlib's) aborts the
# run. CPython frees little at exit by design, so leak detection is off (detect_leaks=0).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
dir=${KINCHAIN_ASAN_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/kinchain-asan.XXXXXX")}
if [[ -z ${KINCHAIN_ASAN_DIR:-} && ${KINCHAIN_ASAN_KEEP:-0} != 1 ]]; then
    trap 'rm -rf "$dir"' EXIT
fi
cc=${CC:-gcc}
python=${PYTHON:-python3}

echo "asan: copying the working tree to $dir"
mkdir -p "$dir"
(cd "$repo" && git ls-files -z --cached --others --exclude-standard |
    while IFS= read -r -d '' f; do [[ -e $f ]] && printf '%s\0' "$f"; done |
    tar --null -T - -cf -) | tar -xf - -C "$dir"

echo "asan: building the C kernels with -fsanitize=address,undefined"
# in CC, so that setup.py's probe of target_clones links with the sanitizers too
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
if ! (cd "$dir" && CC="$cc $sanitize" LDFLAGS="$sanitize" \
    "$python" setup.py -q build_ext --inplace --build-temp "$dir/build/asan") >"$dir/build.log" 2>&1; then
    cat "$dir/build.log"
    exit 1
fi

preload="$("$cc" -print-file-name=libasan.so) $("$cc" -print-file-name=libstdc++.so)"
preload="$preload $("$cc" -print-file-name=libubsan.so)"
echo "asan: running the tests (LD_PRELOAD=$preload)"
cd "$dir"
LD_PRELOAD=$preload \
    ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1} \
    UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    PYTHONPATH="$dir/src" PYTHONDONTWRITEBYTECODE=1 \
    "$python" -m pytest -q -p no:cacheprovider "$@"
