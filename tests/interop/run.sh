#!/usr/bin/env bash
# The rclpy interop suite (issue 4 item 1): one command.
#   1. setup_rclpy.sh: the cached rclpy venv and the acf_msgs Python type support;
#   2. interop_check.py (acf run closed loop: graph, topics, QoS, every acf_msgs type,
#      parameters; then the /rig2 namespace), open_loop_check.py (rotor_sim obeys
#      rclpy_controller.py) and negative_check.py (the checks fail when a node is missing,
#      a topic type is wrong or a parameter is not served) and secure_check.py (acf run
#      --secure against rclpy peers with and without certificates), each in its own private
#      network namespace (README, "Network namespace").
# Needs target/release/{acf,rotor_sim,hub_analyzer,acf_controller} (cargo build --release
# --workspace). Exits non-zero on any failure; the last line is `N passed, M failed`.
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BIN="${ACF_BIN_DIR:-$ROOT/target/release}"
LOG_DIR="$(mktemp -d /tmp/acf-interop-run.XXXXXX)"
passed=0
failed=0

for b in acf rotor_sim hub_analyzer acf_controller; do
    if [ ! -x "$BIN/$b" ]; then
        echo "run.sh: $BIN/$b missing: cargo build --release --workspace" >&2
        echo "0 passed, 1 failed"
        exit 1
    fi
done

t0=$(date +%s.%N)
if ! ENV_FILE="$("$HERE/setup_rclpy.sh")"; then
    echo "FAIL: setup: setup_rclpy.sh"
    echo "0 passed, 1 failed"
    exit 1
fi
echo "PASS: setup: rclpy venv and acf_msgs type support ($(printf '%.1f' "$(echo "$(date +%s.%N) - $t0" | bc)") s)"
passed=$((passed + 1))
# shellcheck disable=SC1090
. "$ENV_FILE"
export ACF_BIN_DIR="$BIN"
# Fast DDS over UDP only. Its default adds a shared-memory transport whose segments live in
# /dev/shm, which `unshare -rn` does not isolate: two suites running at once in two
# namespaces could see each other's participants through it. RustDDS has no shared memory,
# so UDP is the only transport the acf nodes speak anyway.
export FASTDDS_BUILTIN_TRANSPORTS=UDPv4

# A private network namespace with only loopback, multicast routed to it.
in_netns() {
    unshare -rn sh -c 'ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && ACF_PRIVATE_NETNS=1 exec "$0" "$@"' "$@"
}

run_part() {
    local name="$1"; shift
    local log="$LOG_DIR/$name.log"
    local t1 rc p f
    t1=$(date +%s.%N)
    (cd "$ROOT" && in_netns "$ACF_RCLPY_PYTHON" "$@") 2>&1 | tee "$log"
    rc=${PIPESTATUS[0]}
    p=$(grep -c '^PASS: ' "$log")
    f=$(grep -c '^FAIL: ' "$log")
    echo "run.sh: $name: rc $rc, $p passed, $f failed, $(printf '%.1f' "$(echo "$(date +%s.%N) - $t1" | bc)") s"
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        echo "FAIL: $name: exited $rc without a FAIL line (see $log)"
        f=1
    fi
    passed=$((passed + p))
    failed=$((failed + f))
}

run_part interop_check "$HERE/interop_check.py" --no-rig2
run_part interop_rig2 "$HERE/interop_check.py" --only-rig2
run_part open_loop_check "$HERE/open_loop_check.py"
run_part negative_check "$HERE/negative_check.py"
run_part secure_check "$HERE/secure_check.py"

echo "run.sh: logs in $LOG_DIR, total $(printf '%.1f' "$(echo "$(date +%s.%N) - $t0" | bc)") s"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
