#!/usr/bin/env bash
# Set-up of a fresh machine, from the repository root: a virtual environment in .venv with the project and
# its extras at the pinned versions of constraints.txt (the numbers in docs/ were measured with them).
#   bash tools/setup.sh          the package (mjfriction run ...)
#   bash tools/setup.sh --test   also the test extras and the system packages the tests drive: Debian's
#                                chromium and chromium-driver, for the report's browser test, and xvfb, for
#                                the MuJoCo viewer's test (needs root or sudo; skipped when they are on the
#                                PATH already; the viewer draws with Mesa's OpenGL, which xvfb brings)
# Both need a C compiler for the engine plugin (src/mjfriction/engine, compiled at install against the
# pinned MuJoCo): Debian's gcc is installed where none is on the PATH (root or sudo).
set -euo pipefail
cd "$(dirname "$0")/.."
extras="."
if ! command -v cc >/dev/null && ! command -v gcc >/dev/null && ! command -v clang >/dev/null; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq gcc libc6-dev >/dev/null
fi
if [ "${1:-}" = "--test" ]; then
  extras=".[test,ray]"
  if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null || ! command -v Xvfb >/dev/null; then
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium chromium-driver xvfb libgl1-mesa-dri \
      libglx-mesa0 >/dev/null
  fi
fi
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/pip install -q --upgrade pip
# --build-constraint: the build environment too (the engine plugin is compiled against the pinned MuJoCo)
.venv/bin/pip install -q -c constraints.txt --build-constraint constraints.txt -e "$extras"
