# Sourced by the CLI test scripts: a pass/fail count and the check that updates it. Needs
# $work (the test's own folder, created); each script ends with `report_checks`.
failures=0; passed=0
check_log="$(cd "$work" && pwd)/last.log"
check() {  # check NAME COMMAND... : the command must succeed
  local name=$1; shift
  if "$@" >"$check_log" 2>&1; then passed=$((passed + 1)); else echo "FAIL: $name"; cat "$check_log"; failures=$((failures + 1)); fi
}
report_checks() {
  echo "$passed passed, $failures failed"
  [ "$failures" -eq 0 ]
}
