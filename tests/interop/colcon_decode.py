"""Decode every message of a bag with the acf_msgs package that colcon installed.

Usage: colcon_decode.py BAG_DIR INSTALL_DIR MSG_DIR

Run by colcon_msgs.sh with the install tree's setup.sh sourced. Each channel's type
(its MCAP schema name, pkg/msg/Type) is imported as a Python class and every message of
the channel goes through rclpy.serialization.deserialize_message, the C type support
that a subscriber uses. Exits 1 when acf_msgs does not come from INSTALL_DIR, when a
type of acf_msgs (or of a package the venv should have) does not import, when a message does not decode, when the bag has no acf_msgs
topic, or when a type of MSG_DIR that is on a topic of the bag is not decoded.
"""

import importlib
import sys
from collections import Counter
from pathlib import Path


# Packages with no wheel on the Python registry: their topics are listed, not decoded.
UNAVAILABLE = {"tf2_msgs"}


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    bag, install, msg_dir = (Path(a).resolve() for a in sys.argv[1:])
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message

    import acf_msgs.msg

    origin = Path(acf_msgs.msg.__file__).resolve()
    if install not in origin.parents:
        print(f"colcon_decode: acf_msgs comes from {origin}, not from {install}", file=sys.stderr)
        return 1
    print(f"colcon_decode: acf_msgs from {origin.parent}")

    errors = []
    counts = Counter()
    types = {}
    classes = {}
    mcaps = sorted(bag.glob("*.mcap"))
    if not mcaps:
        print(f"colcon_decode: no .mcap file in {bag}", file=sys.stderr)
        return 1
    for path in mcaps:
        with open(path, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages():
                name = schema.name if schema else "?"
                types[channel.topic] = name
                if name not in classes:
                    pkg, kind, typ = (name.split("/") + ["", "", ""])[:3]
                    try:
                        classes[name] = getattr(importlib.import_module(f"{pkg}.{kind}"), typ)
                    except (ImportError, AttributeError, ValueError) as exc:
                        classes[name] = None
                        if pkg == "acf_msgs" or pkg not in UNAVAILABLE:
                            errors.append(f"{channel.topic}: type {name} does not import: {exc!r}")
                cls = classes[name]
                if cls is None:
                    continue
                try:
                    deserialize_message(message.data, cls)
                except Exception as exc:  # noqa: BLE001 - every failure is reported
                    errors.append(f"{path.name}: {channel.topic} ({name}) at {message.log_time}: {exc!r}")
                    continue
                counts[channel.topic] += 1
    for topic in sorted(types):
        if classes.get(types[topic]) is None:
            print(f"  {topic} ({types[topic]}): not decoded, no Python package for its type here")
        else:
            print(f"  {topic} ({types[topic]}): {counts[topic]} decoded")
    acf_types = {n for n in types.values() if n.startswith("acf_msgs/")}
    if not acf_types:
        errors.append("the bag has no acf_msgs topic")
    defined = {f"acf_msgs/msg/{p.stem}" for p in msg_dir.glob("*.msg")}
    unknown = acf_types - defined
    if unknown:
        errors.append(f"acf_msgs types in the bag but not in {msg_dir}: {sorted(unknown)}")
    print(f"colcon_decode: {len(acf_types)} of the {len(defined)} acf_msgs types are on topics of the bag")
    for e in errors:
        print(f"colcon_decode: error: {e}", file=sys.stderr)
    if errors:
        return 1
    print(f"colcon_decode: ok, {sum(counts.values())} messages on {len(types)} topics")
    return 0


if __name__ == "__main__":
    sys.exit(main())
