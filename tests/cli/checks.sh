# Sourced by the CLI test scripts: a pass/fail count and the check that updates it. Needs
# $work (the test's own folder, created); each script ends with `report_checks`.
failures=0; passed=0
check_log="$(cd "$work" && pwd)/last.log"
check() {  # check NAME COMMAND... : the command must succeed
  local name=$1; shift
  if "$@" >"$check_log" 2>&1; then passed=$((passed + 1)); else echo "FAIL: $name"; cat "$check_log"; failures=$((failures + 1)); fi
}
check_fails_with() {  # check_fails_with NAME MESSAGE COMMAND... : must exit non-zero, saying MESSAGE
  local name=$1 message=$2; shift 2
  if "$@" >"$check_log" 2>&1; then echo "FAIL: $name (exit 0)"; cat "$check_log"; failures=$((failures + 1))
  elif ! grep -qF -- "$message" "$check_log"; then echo "FAIL: $name (no '$message')"; cat "$check_log"; failures=$((failures + 1))
  else passed=$((passed + 1)); fi
}
report_checks() {
  echo "$passed passed, $failures failed"
  [ "$failures" -eq 0 ]
}
json_value() {  # json_value FILE KEY[.KEY...] : prints that value of a JSON file (null: empty)
  python3 - "$1" "$2" <<'PY'
import json, sys
value = json.load(open(sys.argv[1]))
for key in sys.argv[2].split("."):
    value = value[int(key)] if isinstance(value, list) else value[key]
print("" if value is None else json.dumps(value) if isinstance(value, (dict, list)) else value)
PY
}
