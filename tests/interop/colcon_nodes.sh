#!/usr/bin/env bash
# Build the three node crates as ROS 2 packages (package.xml with build type ament_cargo)
# with colcon, colcon-ros-cargo and cargo-ament-build from the Python registry, into an
# ament install tree, then check that the launch file acf run writes starts what acf run
# starts and that each of its nodes is in that tree (tests/interop/launch_check.py).
#
#   bash tests/interop/colcon_nodes.sh [WORK_DIR]
#
# cargo-ament-build compiles into the colcon build directory of each package; here
# those are links to the workspace's target/, so the release build already there is
# reused (a cold build of each package would take 10-20 min). Exits 1 when the build or
# a check fails.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
say() { echo "colcon_nodes: $*" >&2; }
WORK="${1:-$(mktemp -d)}"
mkdir -p "$WORK"
WORK="$(cd "$WORK" && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"

ENV_FILE="$(bash "$HERE/setup_rclpy.sh" | tail -n 1)"
# shellcheck disable=SC1090
. "$ENV_FILE"
VENV="$(dirname "$(dirname "$ACF_RCLPY_PYTHON")")"
PY="$ACF_RCLPY_PYTHON"
PACKAGES=(colcon-core colcon-ros colcon-package-selection colcon-output colcon-cargo
          colcon-ros-cargo cargo-ament-build)
STAMP="$VENV/.acf-colcon-cargo-ok"
if [ ! -f "$STAMP" ] || [ ! -x "$VENV/bin/cargo-ament-build" ]; then
    say "installing ${PACKAGES[*]}"
    "$PY" -m pip install --quiet --disable-pip-version-check "${PACKAGES[@]}" >&2
    touch "$STAMP"
fi

PKGS=(rotor_sim_node hub_analyzer_node acf_controller_node)
mkdir -p "$WORK/build"
for p in "${PKGS[@]}"; do
    rm -rf "${WORK:?}/build/$p"
    ln -s "$TARGET" "$WORK/build/$p"
done
say "colcon build of ${PKGS[*]} (in $WORK)"
t0=$(date +%s)
(
    cd "$WORK"
    export PATH="$VENV/bin:$PATH" AMENT_PREFIX_PATH="$VENV"
    unset PYTHONPATH LD_LIBRARY_PATH
    colcon build --base-paths "$ROOT/nodes/rotor_sim/node" "$ROOT/nodes/hub_analyzer/node" \
        "$ROOT/nodes/acf_controller/node" --build-base build --install-base install \
        --executor sequential --cargo-args --release \
        --event-handlers console_direct- >"$WORK/colcon_build.txt" 2>&1 || {
        tail -n 40 "$WORK/colcon_build.txt" >&2
        say "colcon build failed (full output: $WORK/colcon_build.txt)"
        exit 1
    }
)
say "built in $(( $(date +%s) - t0 )) s"
# colcon leaves its own files in each package's build directory: here, target/.
for f in colcon_build.rc colcon_command_prefix_build.sh colcon_command_prefix_build.sh.env; do
    rm -f "$TARGET/$f"
done
python3 "$HERE/launch_check.py" --install "$WORK/install"
