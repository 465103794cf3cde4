#!/usr/bin/env bash
# Checks scripts/vcan-run itself: exit code, stdout/stderr separation, cwd,
# argument quoting and SIDESLIP_* passing, a usable vcan0 with ip/candump/
# cansend (deleted and re-created mid-run), the timeout, and a clear failure
# when no path works. Usage: vcan_run_test.sh REPO_DIR
set -uo pipefail
repo=${1:?usage: vcan_run_test.sh REPO_DIR}
run="$repo/scripts/vcan-run"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
check() { # name, condition result (0 = ok), detail
  if [[ $2 -eq 0 ]]; then
    passed=$((passed + 1))
    echo "ok   $1"
  else
    failed=$((failed + 1))
    echo "FAIL $1: $3"
  fi
}

"$run" --check
check "--check finds a path" $? "vcan-run --check failed"

# One run covers the in-guest checks, so only one VM boots for them.
cat >"$tmp/inner.sh" <<'INNER'
set -u
echo "cwd=$PWD"
echo "foo=$SIDESLIP_TEST_FOO"
printf 'arg=[%s]\n' "$@"
ip link show dev vcan0 | grep -q 'UP' && echo "vcan0=up"
candump -n 1 vcan0 >/tmp/dump.txt &
sleep 0.5
cansend vcan0 1AB#C0FFEE
wait
grep -Eq '1AB +\[3\] +C0 FF EE' /tmp/dump.txt && echo "candump=ok"
ip link del dev vcan0 && ip link add dev vcan0 type vcan && ip link set up dev vcan0 && echo "recreate=ok"
# The native path, exercised where the kernel has vcan (in the guest when the
# outer run used the VM): vcan0 missing -> created by vcan-run itself.
ip link del dev vcan0
"$SIDESLIP_TEST_REPO/scripts/vcan-run" --check | grep -q 'native (kernel has AF_CAN; vcan0 will be created)' &&
  echo "check-native=ok"
"$SIDESLIP_TEST_REPO/scripts/vcan-run" -- ip link show dev vcan0 | grep -q UP && echo "native-create=ok"
echo "to-stderr" >&2
exit 7
INNER
# shellcheck disable=SC2016 # literal $c on purpose
(cd "$tmp" && SIDESLIP_TEST_FOO='a b$c' SIDESLIP_TEST_REPO="$repo" "$run" -- bash "$tmp/inner.sh" "x y" "it's") \
  >"$tmp/out" 2>"$tmp/err"
rc=$?
check "exit code comes back" $((rc != 7)) "rc=$rc (want 7); stderr: $(cat "$tmp/err")"
grep -qx "cwd=$tmp" "$tmp/out"; check "same working directory" $? "$(cat "$tmp/out")"
# shellcheck disable=SC2016
grep -qx 'foo=a b$c' "$tmp/out"; check "SIDESLIP_* passed verbatim" $? "$(cat "$tmp/out")"
grep -qx 'arg=\[x y\]' "$tmp/out" && grep -qx "arg=\[it's\]" "$tmp/out"
check "arguments quoted" $? "$(cat "$tmp/out")"
grep -qx 'vcan0=up' "$tmp/out"; check "vcan0 is up" $? "$(cat "$tmp/out")"
grep -qx 'candump=ok' "$tmp/out"; check "candump/cansend work on vcan0" $? "$(cat "$tmp/out")"
grep -qx 'recreate=ok' "$tmp/out"; check "vcan0 can be deleted and re-created" $? "$(cat "$tmp/out")"
grep -qx 'check-native=ok' "$tmp/out"; check "--check reports native where vcan exists" $? "$(cat "$tmp/out")"
grep -qx 'native-create=ok' "$tmp/out"; check "native path creates a missing vcan0" $? "$(cat "$tmp/out")"
grep -qx 'to-stderr' "$tmp/err" && ! grep -q 'to-stderr' "$tmp/out"
check "stderr kept apart from stdout" $? "$(cat "$tmp/err")"

mkdir -p "$tmp/w"
SIDESLIP_VCAN_WRITABLE="$tmp/w" "$run" -- sh -c "echo written >'$tmp/w/file'" \
  >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 && $(cat "$tmp/w/file" 2>/dev/null) == written ]]
check "SIDESLIP_VCAN_WRITABLE folder comes back written" $? "rc=$rc; stderr: $(cat "$tmp/err")"

SIDESLIP_VCAN_TIMEOUT=20 "$run" -- sleep 600 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -ne 0 ]] && grep -q 'timed out after 20 s' "$tmp/err"
check "a hang is killed by the timeout" $? "rc=$rc; stderr: $(cat "$tmp/err")"

SIDESLIP_VCAN_FORCE_VM=1 SIDESLIP_VCAN_QEMU=/nonexistent/qemu "$run" -- true >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -ne 0 ]] && grep -q 'not usable: /nonexistent/qemu not found' "$tmp/err"
check "no usable path is a clear failure" $? "rc=$rc; stderr: $(cat "$tmp/err")"

echo "vcan_run_test: $passed passed, $failed failed"
((failed == 0))
