# check.sh: what the shell tests of the CLI share (sourced, not run): a
# scratch directory $dir removed on exit, the system Python as $py, and
# `check NAME COMMAND...`, which counts a pass or prints "FAIL: NAME";
# `summary` prints the counts and fails when any check did.
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
check() { # name, then a command that must succeed
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
summary() {
  echo "$pass passed, $fail failed"
  test "$fail" = 0
}
py=/usr/bin/python3
