#!/usr/bin/env python3
"""The secured loop (acf run --secure) against real rclpy peers (Fast DDS).

Run inside the private network namespace with setup_rclpy.sh's env file sourced (run.sh
does both). Creates a keystore (acf keystore create), then:

  1. control: an rclpy peer without certificates hears the unsecured loop (so that its
     hearing nothing below means something);
  2. the secured loop beside an rclpy peer without certificates that subscribes to
     rotor/revolution and sends, blind, a 0.9 rad FlapCommand and a `hold` for every
     revolution number in turn: it hears no revolution, the run ends ok at the result of
     the unsecured run, bit for bit, and its recorder saw no foreign message;
  3. interoperability (informational): an rclpy peer with the keystore's /acf/observer
     enclave (ROS_SECURITY_ENABLE=true, Fast DDS's DDS Security) beside the secured loop;
     PASS when it hears the loop, and a NOTE naming what it heard otherwise. The
     ros-jazzy Fast DDS wheels of the Python registry are built without DDS Security
     ("This Fast DDS version doesn't have the security libraries"), so this ends in the
     NOTE there; with a Fast DDS built with -DSECURITY=ON it is a real check.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

from interop_util import BIN, PARAMS, Proc, Results, qos_for, require_private_netns

HERE = pathlib.Path(__file__).resolve().parent
ACF = str(BIN / "acf")
ROGUE_RAD = 0.9
BLIND_WINDOW = 400


def peer_script(mode: str, seconds: float, out: pathlib.Path) -> list[str]:
    """A peer process: `listen` counts revolutions; `rogue` also sends blind commands."""
    code = f"""
import json, sys, time
import rclpy
from acf_msgs.msg import FlapCommand, RevolutionSamples
sys.path.insert(0, {str(HERE)!r})
from interop_util import qos_for
rclpy.init()
node = rclpy.create_node("acf_secure_peer")
heard = []
node.create_subscription(RevolutionSamples, "rotor/revolution", lambda m: heard.append(m.revolution), qos_for(True, 200))
pub = node.create_publisher(FlapCommand, "acf/flap_command", qos_for(True))
sent = 0
guess = 0
t0 = time.monotonic()
while time.monotonic() - t0 < {seconds}:
    rclpy.spin_once(node, timeout_sec=0.001)
    if {mode!r} == "rogue":
        for mode_ in ("control", "hold"):
            m = FlapCommand()
            m.for_revolution = guess
            m.mode = mode_
            m.harmonics = [2, 3, 4, 5]
            m.cos_rad = [{ROGUE_RAD} if mode_ == "control" else 0.0] * 4
            m.sin_rad = [0.0] * 4
            pub.publish(m)
            sent += 1
        guess = (guess + 1) % {BLIND_WINDOW}
json.dump({{"heard": len(heard), "sent": sent}}, open({str(out)!r}, "w"))
node.destroy_node()
rclpy.shutdown()
"""
    return [sys.executable, "-c", code]


def run_loop(tmp: pathlib.Path, name: str, extra: list[str]) -> subprocess.Popen:
    out = tmp / name
    out.mkdir()
    return subprocess.Popen([ACF, "run", str(PARAMS), "--quiet", "--out-dir", str(out), *extra],
                            stdin=subprocess.DEVNULL, stdout=open(tmp / f"{name}.log", "w"),
                            stderr=subprocess.STDOUT)


def summary(tmp: pathlib.Path, name: str) -> dict:
    runs = [p for p in (tmp / name).iterdir() if p.is_dir()]
    return json.loads((runs[0] / "summary.json").read_text())


def comparable(s: dict) -> dict:
    return {k: v for k, v in s.items()
            if k not in ("wall_time_s", "refused", "dds_security", "params_file", "git_commit")}


def main() -> int:
    require_private_netns()
    R = Results("secure")
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="acf-secure-"))
    print(f"secure: logs in {tmp}", flush=True)
    ks = tmp / "keystore"
    rc = subprocess.run([ACF, "keystore", "create", str(ks)], capture_output=True, text=True)
    if not R.check("acf keystore create", rc.returncode == 0, rc.stderr):
        return R.summary()
    plain_env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_SECURITY_")}

    # 1. Control: the peer hears an unsecured loop.
    loop = run_loop(tmp, "plain", [])
    peer = Proc("peer_plain", peer_script("listen", 12.0, tmp / "peer_plain.json"), tmp, env=plain_env)
    loop_rc = loop.wait(120)
    peer_rc = peer.wait(30)
    heard = json.loads((tmp / "peer_plain.json").read_text())["heard"] if peer_rc == 0 else -1
    R.check(f"control: an rclpy peer without certificates hears the unsecured loop ({heard} revolutions)",
            loop_rc == 0 and heard > 20, f"loop rc {loop_rc}, peer rc {peer_rc}\n{peer.tail()}")
    s_plain = summary(tmp, "plain") if loop_rc == 0 else {}

    # 2. The secured loop and the unauthenticated rogue.
    loop = run_loop(tmp, "secure", ["--secure", "--keystore", str(ks)])
    rogue = Proc("peer_rogue", peer_script("rogue", 14.0, tmp / "peer_rogue.json"), tmp, env=plain_env)
    loop_rc = loop.wait(180)
    rogue_rc = rogue.wait(30)
    r = json.loads((tmp / "peer_rogue.json").read_text()) if rogue_rc == 0 else {"heard": -1, "sent": 0}
    R.check(f"an unauthenticated rclpy peer hears nothing of the secured loop "
            f"({r['heard']} revolutions; it sent {r['sent']} blind commands)",
            r["heard"] == 0 and r["sent"] > 1000, f"rc {rogue_rc}\n{rogue.tail()}")
    if R.check("the secured loop beside it exits 0", loop_rc == 0,
               (tmp / "secure.log").read_text()[-2000:]):
        s_sec = summary(tmp, "secure")
        R.check("the secured loop's summary says dds_security enabled",
                s_sec.get("dds_security", {}).get("enabled") is True, str(s_sec.get("dds_security")))
        R.check("no foreign message reached the secured loop's recorder",
                s_sec["refused"]["foreign_total"] == 0, str(s_sec["refused"]))
        R.check("the secured loop ends at the unsecured loop's result, bit for bit",
                bool(s_plain) and comparable(s_sec) == comparable(s_plain),
                f"status {s_sec.get('status')}")

    # 3. Interoperability with Fast DDS's DDS Security (informational).
    sec_env = dict(plain_env, ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce",
                   ROS_SECURITY_KEYSTORE=str(ks), ROS_SECURITY_ENCLAVE_OVERRIDE="/acf/observer")
    loop = run_loop(tmp, "secure_observed", ["--secure", "--keystore", str(ks)])
    obs = Proc("peer_observer", peer_script("listen", 14.0, tmp / "peer_observer.json"), tmp, env=sec_env)
    loop_rc = loop.wait(180)
    obs_rc = obs.wait(30)
    o = json.loads((tmp / "peer_observer.json").read_text()) if obs_rc == 0 else {"heard": -1}
    if o["heard"] > 20 and loop_rc == 0:
        R.check(f"an rclpy peer with the /acf/observer enclave hears the secured loop "
                f"({o['heard']} revolutions)", True)
    else:
        print(f"NOTE: secure: an rclpy (Fast DDS) peer with the /acf/observer enclave heard "
              f"{o['heard']} revolutions of the secured loop (loop rc {loop_rc}, peer rc {obs_rc}); "
              f"Fast DDS and RustDDS did not complete DDS Security here:\n{obs.tail(8)}", flush=True)
    return R.summary()


if __name__ == "__main__":
    sys.exit(main())
