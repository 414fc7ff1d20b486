# Shared by the CLI shell tests (sourced): a temporary directory removed on exit, and the checks.
#   check WANT_CODE DESCRIPTION COMMAND…   runs COMMAND, its output in $out, its exit code in $code
#   expect_in NEEDLE DESCRIPTION           $out contains NEEDLE
#   smoke_with_methods OUT METHODS_JSON    the smoke peg-hole scenario with these methods → OUT
# A failed check sets fail=1; the test ends with `exit $fail`.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
check() {  # expected_code description command...
  local want="$1" what="$2"
  shift 2
  out=$("$@" 2>&1)
  code=$?
  if [ "$code" -ne "$want" ]; then bad "$what: exit $code, want $want; output: $out"; else ok "$what"; fi
}
expect_in() {  # needle description
  case "$out" in
    *"$1"*) echo "ok:   … mentions '$1'" ;;
    *) bad "$2: output lacks '$1': $out" ;;
  esac
}
smoke_with_methods() {  # OUT METHODS_JSON (needs $root, the source tree)
  local py=/usr/bin/python3
  [ -x "$py" ] || py=python3
  "$py" - "$root/scenarios/smoke/peg_hole_short.json" "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["methods"] = json.loads(sys.argv[3])
j["name"] = "smoke_with_methods"
json.dump(j, open(sys.argv[2], "w"), indent=2)
PY
}
