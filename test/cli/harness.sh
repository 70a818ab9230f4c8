# Shared by the command's contract scripts (source it after setting `tool` and `model`): a
# scratch directory removed on exit, pass/fail counters, and two helpers.
#   check DESCRIPTION COMMAND...   counts COMMAND's success, names a failure on stderr
#   status_of COMMAND...           runs COMMAND (stdout to $work/out, stderr to $work/err),
#                                  prints its exit status
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failures=0
passes=0
check() {
  local what="$1"; shift
  if "$@"; then passes=$((passes + 1)); else failures=$((failures + 1)); echo "FAILED: $what" >&2; fi
}
status_of() { "$@" >"$work/out" 2>"$work/err"; echo $?; }
