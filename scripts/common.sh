#!/usr/bin/env bash
# Helpers shared by the scripts in this directory. Source it, don't run it.
set -euo pipefail

CGAL_WM_REQUIRED_PACKAGES=(
  libcgal-dev libeigen3-dev libboost-dev libboost-program-options-dev
  catch2 libgmp-dev libmpfr-dev cmake g++ nlohmann-json3-dev
)
CGAL_WM_OPTIONAL_PACKAGES=(ccache clang libclang-rt-14-dev)

log()  { printf '==> %s\n' "$*"; }
warn() { printf 'warning: %s\n' "$*" >&2; }

pkg_installed() {
  local status
  status="$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null)" || return 1
  [[ "$status" == "install ok installed" ]]
}

# Print the command prefix needed to run apt-get as root ("" when already
# root, "sudo" when available); fail when neither applies.
_root_prefix() {
  if [[ "$(id -u)" -eq 0 ]]; then
    printf ''
  elif command -v sudo >/dev/null 2>&1; then
    printf 'sudo'
  else
    return 1
  fi
}

_apt_install() {
  local prefix="$1"; shift
  # shellcheck disable=SC2086  # $prefix is empty or "sudo"
  $prefix env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "$@"
}

# Make sure the Debian packages needed to build and test are present.
# Set CGAL_WM_SKIP_PACKAGES=1 to skip the check entirely.
ensure_packages() {
  if [[ "${CGAL_WM_SKIP_PACKAGES:-0}" == 1 ]]; then
    return 0
  fi
  if ! command -v dpkg-query >/dev/null 2>&1; then
    warn "dpkg-query not found; not a Debian-like system, skipping the package check"
    return 0
  fi

  local p missing=() missing_optional=()
  for p in "${CGAL_WM_REQUIRED_PACKAGES[@]}"; do
    pkg_installed "$p" || missing+=("$p")
  done
  for p in "${CGAL_WM_OPTIONAL_PACKAGES[@]}"; do
    pkg_installed "$p" || missing_optional+=("$p")
  done

  if [[ ${#missing[@]} -eq 0 && ${#missing_optional[@]} -eq 0 ]]; then
    return 0
  fi

  local prefix
  if ! prefix="$(_root_prefix)"; then
    if [[ ${#missing[@]} -eq 0 ]]; then
      warn "optional package(s) not installed: ${missing_optional[*]} (continuing without)"
      return 0
    fi
    printf 'error: missing Debian packages: %s\n' "${missing[*]}" >&2
    printf 'Run as root:\n' >&2
    printf '  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends %s\n' \
      "${missing[*]} ${missing_optional[*]}" >&2
    exit 2
  fi

  log "installing packages: ${missing[*]} ${missing_optional[*]}"
  # shellcheck disable=SC2086
  if ! $prefix apt-get update; then
    if [[ ${#missing[@]} -gt 0 ]]; then
      printf 'error: apt-get update failed\n' >&2
      exit 2
    fi
    warn "apt-get update failed; continuing without ${missing_optional[*]}"
    return 0
  fi
  if [[ ${#missing[@]} -gt 0 ]]; then
    if ! _apt_install "$prefix" "${missing[@]}"; then
      printf 'error: could not install: %s\n' "${missing[*]}" >&2
      exit 2
    fi
  fi
  if [[ ${#missing_optional[@]} -gt 0 ]]; then
    _apt_install "$prefix" "${missing_optional[@]}" ||
      warn "could not install optional package(s) ${missing_optional[*]}; continuing"
  fi
}

# Absolute path of a directory given relative to the repository root.
abs_path() {
  case "$1" in
    /*) printf '%s\n' "$1" ;;
    *)  printf '%s/%s\n' "$CGAL_WM_ROOT" "$1" ;;
  esac
}

CGAL_WM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC2034  # used by the scripts sourcing this file
CGAL_WM_BUILD_ROOT="$(abs_path "${CGAL_WM_BUILD_DIR:-build}")"

# Parallel build jobs (default: one a core); CGAL translation units need about 1 GiB each.
# shellcheck disable=SC2034  # used by the scripts sourcing this file
CGAL_WM_JOBS="${CGAL_WM_JOBS:-$(nproc)}"

# ccache keys on relative paths below the checkout, so that a fresh clone elsewhere (as CI
# makes) reuses the objects of an earlier build of the same sources.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$CGAL_WM_ROOT}"
