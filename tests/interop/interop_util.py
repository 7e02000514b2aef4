"""Shared helpers of the rclpy interop checks (interop_check.py, open_loop_check.py).

Results: each check prints `PASS: name` or `FAIL: name: why`; run.sh counts those lines.
Waiting: always by polling with a deadline (discovery takes 0.05-2.5 s), never a fixed sleep.
"""

from __future__ import annotations

import math
import os
import pathlib
import signal
import subprocess
import sys
import time
from typing import Callable, Iterable

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("ACF_BIN_DIR", ROOT / "target" / "release"))
PARAMS = ROOT / "params" / "mu030_qs_uniform.yaml"

# The topic contract of nodes/ros/src/topics.rs: relative name -> (type, reliable).
TOPICS = {
    "rotor/revolution": ("acf_msgs/msg/RevolutionSamples", True),
    "rotor/hub_harmonics": ("acf_msgs/msg/HubHarmonics", True),
    "rotor/trim": ("acf_msgs/msg/TrimState", True),
    "acf/flap_command": ("acf_msgs/msg/FlapCommand", True),
    "acf/status": ("acf_msgs/msg/ControllerStatus", True),
    "rotor/state": ("acf_msgs/msg/RotorState", False),
    "rotor/hub_wrench": ("geometry_msgs/msg/WrenchStamped", False),
    "/clock": ("rosgraph_msgs/msg/Clock", False),
}
LOCKSTEP_DEPTH = 32


def full_name(ns: str, rel: str) -> str:
    if rel.startswith("/"):
        return rel
    return f"{ns.rstrip('/')}/{rel}" if ns != "/" else f"/{rel}"


class Results:
    def __init__(self, prefix: str):
        self.prefix = prefix
        self.passed = 0
        self.failed = 0

    def check(self, name: str, ok: bool, why: str = "") -> bool:
        if ok:
            self.passed += 1
            print(f"PASS: {self.prefix}: {name}", flush=True)
        else:
            self.failed += 1
            print(f"FAIL: {self.prefix}: {name}: {why}", flush=True)
        return ok

    def fail(self, name: str, why: str) -> None:
        self.check(name, False, why)

    def summary(self) -> int:
        print(f"{self.prefix}: {self.passed} checks passed, {self.failed} failed", flush=True)
        return 0 if self.failed == 0 else 1


def require_private_netns() -> None:
    """README, "Network namespace": DDS only inside a private namespace with loopback only."""
    if os.environ.get("ACF_PRIVATE_NETNS") != "1":
        sys.exit("refusing to open DDS sockets: run inside the private network namespace "
                 "(tests/interop/run.sh wraps this; ACF_PRIVATE_NETNS=1 is not set)")
    import socket

    ifaces = sorted(name for _, name in socket.if_nameindex())  # this netns (not /sys's)
    if ifaces != ["lo"]:
        sys.exit(f"refusing to open DDS sockets: network interfaces {ifaces}, expected only lo")


def finite(xs: Iterable[float]) -> bool:
    return all(math.isfinite(x) for x in xs)


def spin_until(node, pred: Callable[[], bool], timeout: float, step: float = 0.02) -> bool:
    import rclpy

    deadline = time.monotonic() + timeout
    while True:
        if pred():
            return True
        if time.monotonic() > deadline:
            return False
        rclpy.spin_once(node, timeout_sec=step)


def call_service(node, client, request, timeout: float = 5.0):
    """Call a service, polling; returns the response or raises TimeoutError."""
    if not client.wait_for_service(timeout_sec=timeout):
        raise TimeoutError(f"service {client.srv_name} not available within {timeout} s")
    fut = client.call_async(request)
    if not spin_until(node, fut.done, timeout):
        raise TimeoutError(f"no answer from {client.srv_name} within {timeout} s")
    return fut.result()


def qos_for(reliable: bool, depth: int | None = None):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    if reliable:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth or LOCKSTEP_DEPTH,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth or 10,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


class Proc:
    """A child process with its output in a log file; stopped by its own pid only."""

    def __init__(self, name: str, argv: list[str], log_dir: pathlib.Path, env=None):
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self.log = open(self.log_path, "w")
        self.argv = argv
        self.p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=self.log,
                                  stderr=subprocess.STDOUT, cwd=ROOT, env=env)

    def poll(self):
        return self.p.poll()

    def wait(self, timeout: float):
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, grace: float = 3.0):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
            if self.wait(grace) is None:
                self.p.kill()
                self.p.wait()
        self.log.close()
        return self.p.returncode

    def tail(self, n: int = 15) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(f"    {self.name}| {line}" for line in lines[-n:])


def node_cmd(node: str, *ros_args: str) -> list[str]:
    return [str(BIN / node), "--ros-args", *ros_args]
