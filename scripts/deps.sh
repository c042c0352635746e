#!/usr/bin/env bash
# Install everything RACS needs to build, test and run its demo.
#
# Called by `make test`, `make demo` and `make` itself. Idempotent: when all
# is present it finishes in well under a second. Prints one clear sentence
# (and exits non-zero) when it cannot install what is missing.
set -u

ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV=${RACS_VENV:-$ROOT/.venv}
QUIET=${RACS_DEPS_QUIET:-0}

# Debian 12 packages. Later modules add theirs here, in one place.
APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config check
  libopencv-dev libeigen3-dev
  gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi
  python3-venv
  avrdude
  libpng-dev zlib1g-dev libjansson-dev libcjson-dev
  libbullet-dev
  clang-14 libclang-rt-14-dev
  iproute2 util-linux
  locales
  libcli11-dev libyaml-cpp-dev
  libaravis-dev aravis-tools libusb-1.0-0-dev   # GenICam cameras (vision/camera_aravis); aravis-0.8.pc needs libusb-1.0.pc
)
# PyPI packages for the project-local virtualenv.
PIP_PACKAGES=(numpy pytest matplotlib build auditwheel patchelf mypy)

say() { [ "$QUIET" = 1 ] || echo "deps: $*"; }
die() { echo "deps: $*" >&2; exit 1; }

missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  # One dpkg-query call for all packages keeps the no-op case fast.
  installed=$(dpkg-query -W -f='${Package} ${db:Status-Abbrev}\n' "${APT_PACKAGES[@]}" 2>/dev/null | awk '$2 ~ /^ii/ {print $1}')
  for p in "${APT_PACKAGES[@]}"; do
    grep -qx "$p" <<<"$installed" || missing+=("$p")
  done
else
  die "this is not a Debian-like system (no dpkg-query); install the packages listed in scripts/deps.sh by hand."
fi

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    die "missing Debian packages (${missing[*]}); run 'sudo scripts/deps.sh' once, or install them as root."
  fi
  command -v apt-get >/dev/null 2>&1 || die "missing packages (${missing[*]}) and no apt-get to install them."
  say "installing ${missing[*]} (apt-get; this takes a few minutes once)"
  export DEBIAN_FRONTEND=noninteractive
  log=$(mktemp)
  if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    tail -n 5 "$log" >&2
    rm -f "$log"
    die "apt-get could not install ${missing[*]} (see the lines above)."
  fi
  rm -f "$log"
fi

# A comma-decimal locale for the c.locale test (text files must not
# depend on the process locale). localedef writes /usr/lib/locale.
TEST_LOCALE=de_DE.UTF-8
if ! locale -a 2>/dev/null | grep -qix 'de_DE.utf8'; then
  [ "$(id -u)" = 0 ] || die "the $TEST_LOCALE locale is missing; run 'sudo scripts/deps.sh' once (it runs localedef)."
  say "generating the $TEST_LOCALE locale (localedef)"
  localedef -i de_DE -c -f UTF-8 "$TEST_LOCALE" || die "localedef could not generate $TEST_LOCALE."
fi

# Project-local virtualenv (git-ignored) with numpy and pytest.
PY=${PYTHON:-python3}
# Prefer Debian's interpreter for the venv when the PATH one lacks venv/ensurepip.
if [ ! -x "$VENV/bin/python" ]; then
  say "creating virtualenv $VENV"
  "$PY" -m venv "$VENV" >/dev/null 2>&1 || /usr/bin/python3 -m venv "$VENV" >/dev/null 2>&1 \
    || die "could not create a virtualenv at $VENV (is python3-venv installed?)."
fi
stamp="$VENV/.racs-deps"
want="${PIP_PACKAGES[*]}"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  say "installing ${PIP_PACKAGES[*]} into $VENV (pip)"
  log=$(mktemp)
  if ! "$VENV/bin/python" -m pip install -q --disable-pip-version-check "${PIP_PACKAGES[@]}" >"$log" 2>&1; then
    tail -n 5 "$log" >&2
    rm -f "$log"
    die "pip could not install ${PIP_PACKAGES[*]} (see the lines above)."
  fi
  rm -f "$log"
  echo "$want" >"$stamp"
fi
exit 0
