#!/usr/bin/env python3
"""The fault suite's tally: every fault, rogue input and damaged bag the tests try.

    bash tests/fault_suite.sh          # run the suite's tests, then this tally
    python3 tests/fault_suite.py       # tally the records of the last test run

Each case is checked by a test (tests/dds_loop.rs, interrupt.rs, bag_faults.rs,
bad_flags.rs, malformed_params.rs, nodes/bag/tests/fuzz.rs) which, once its checks
have passed, appends a record to target/fault-suite/records.jsonl with its figures. A
case without a record failed (or did not run); a case that lost data fails too. The
last line is `N passed, M failed`; the exit code is 1 if M > 0.
"""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "target" / "fault-suite" / "records.jsonl"

# Every case the suite must record, by group, as the tests name them.
EXPECTED = {
    "rogue inputs": [
        "unsecured loop: a foreign node's 0.9 rad command, hold, malformed commands and forged HubHarmonics",
        "two runs on one DDS domain: each takes only its own nodes' messages",
        "secured loop: a peer without certificates, blind rogue commands, holds and HubHarmonics",
        "secured loop: a controller certificate of another CA, blind commands and HubHarmonics",
        "secured loop: the keystore's observer asks for the command and harmonics writers",
        "invalid ROS_DOMAIN_ID (abc, -1, 300, 1.5): exit 2 naming it",
        "acf bag play --rate 1e-30, nan, -1, inf, fast: exit 2 naming it",
        "malformed params files (tests/malformed): each refused naming file, line and key",
    ],
    "honest exit status": [
        "-p rotor_sim:run.max_revolutions:=12: exit 1, the same status over DDS and in one process",
        "-p acf_controller:convergence.max_steps:=1: exit 1, the same status over DDS and in one process",
        "-p rotor_sim:measurement.hub_noise:=1.0: exit 1, the same status over DDS and in one process",
        "-p rotor_sim:lockstep.delta_max_deg:=5 rotor_sim:lockstep.timeout_s:=3: exit 1, the same status over DDS and in one process",
    ],
    "faults survived": [
        "acf_controller killed mid-run: the run stops at once naming it, bag and summary kept",
        "kill -9 of the launcher: its three nodes die with it (parent-death signal)",
        "SIGINT in one process: status interrupted, exit 130, bag finished",
        "SIGTERM to the DDS launcher: forwarded, nodes stopped, status interrupted, bag finished",
        "Ctrl-C to the process group of a DDS run (launchers and nodes): status interrupted, bag finished",
        "disk full: the table printed, the first error named, no partial summary.json, the bag readable to the full disk",
    ],
    "bags corrupted": [
        "a flipped bit (bag info, report) and a file that is not MCAP: exit 1 naming file and byte",
        "a bag cut at two thirds: bag info reads it to the cut and says \"Truncated\"",
        "a bag cut by kill -9: acf bag repair keeps every message before the cut; rosbags and mcap open it",
        "a chunk asking for 4.8e18 bytes (once an abort): an error naming the offset",
        "a zeroed 4 KiB block at every 509th byte (once a panic): an error, or a prefix of what was recorded",
        "every bit flip in a chunk's last 200 compressed bytes (once played with exit 0): caught by its CRC",
        "a zip file (once an empty bag): not an MCAP file",
    ],
}


def main() -> int:
    records = {}
    bad_lines = 0
    if RECORDS.exists():
        for line in RECORDS.read_text().splitlines():
            if line.strip():
                try:
                    r = json.loads(line)
                    records[(r["group"], r["case"])] = r["figures"]
                except (ValueError, KeyError, TypeError):
                    bad_lines += 1
                    print(f"fault suite: unreadable record: {line[:200]}")
    passed = failed = 0
    totals = {}
    print(f"fault suite: {RECORDS.relative_to(ROOT)}")
    for group, cases in EXPECTED.items():
        print(group)
        for case in cases:
            fig = records.pop((group, case), None)
            if fig is None:
                failed += 1
                print(f"  FAIL  {case}: no record (its test failed or did not run)")
                continue
            lost = fig.get("data_lost", 0)
            ok = lost == 0
            passed += ok
            failed += not ok
            for k, v in fig.items():
                totals[k] = totals.get(k, 0) + v
            figures = ", ".join(f"{k} {v}" for k, v in fig.items())
            print(f"  {'PASS' if ok else 'FAIL'}  {case}  [{figures}]")
    for (group, case) in records:
        print(f"  note: a record not in the expected list: {group}: {case}")
    t = lambda k: totals.get(k, 0)
    print(
        f"rogue inputs tried {t('rogue_tried')}, refused {t('rogue_refused')} "
        f"(results changed: {t('result_changed')}); "
        f"bags corrupted {t('bags_tried')}, handled {t('bags_handled')}; "
        f"faults survived {len(EXPECTED['faults survived'])} "
        f"(revolutions flown {t('revolutions_flown')}, in the bags {t('revolutions_in_bag')}, "
        f"nodes left behind {t('nodes_left')}); data lost {t('data_lost')}"
    )
    if bad_lines:
        failed += 1
        print(f"  FAIL  {bad_lines} unreadable records")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
