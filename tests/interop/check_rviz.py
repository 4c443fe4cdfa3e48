#!/usr/bin/python3
"""Checks ros2/afford.rviz without rviz2: it is YAML, each display is one of rviz_default_plugins'
with the fields it needs, every topic it shows is one afford publishes (launch_scripts/security.sh
lists what each component publishes) or robot_state_publisher's /robot_description, the QoS it
asks for is what the topic offers, and the fixed frame is the components' default world frame.
Usage: check_rviz.py RVIZ_FILE SECURITY_SH
"""
import re
import sys

import yaml

KNOWN = {"rviz_default_plugins/Grid", "rviz_default_plugins/TF", "rviz_default_plugins/RobotModel",
         "rviz_default_plugins/PointCloud2", "rviz_default_plugins/MarkerArray"}
# Topics afford publishes as state (transient local) or as a sensor stream (best effort).
LATCHED = {"/afford/markers", "/afford/reachability/markers", "/robot_description"}
BEST_EFFORT = {"/afford/camera/points"}


def main() -> int:
    config = yaml.safe_load(open(sys.argv[1]))
    published = set()
    for line in open(sys.argv[2]):
        m = re.match(r'^PUB\[\w+\]="([^"]*)"', line)
        if m:
            published.update(t for t in m.group(1).split() if t.startswith("/"))
    published.add("/robot_description")
    failures = []
    manager = config["Visualization Manager"]
    if manager["Global Options"]["Fixed Frame"] != "world":
        failures.append(f"fixed frame {manager['Global Options']['Fixed Frame']!r} is not world")
    shown = []
    for d in manager["Displays"]:
        if d.get("Class") not in KNOWN:
            failures.append(f"display {d.get('Name')!r}: unknown class {d.get('Class')!r}")
        topic = d.get("Topic") or d.get("Description Topic")
        if topic is None:
            continue
        name = topic["Value"]
        shown.append(name)
        if name not in published:
            failures.append(f"display {d['Name']!r}: {name} is published by no component")
        durability = topic.get("Durability Policy", "Volatile")
        reliability = topic.get("Reliability Policy", "Reliable")
        if name in LATCHED and durability != "Transient Local":
            failures.append(f"{name} is latched: the display must ask for Transient Local, not {durability}")
        if name in BEST_EFFORT and reliability != "Best Effort":
            failures.append(f"{name} is best effort: a Reliable reader would never match")
    for needed in ("/afford/camera/points", "/afford/markers", "/robot_description"):
        if needed not in shown:
            failures.append(f"no display shows {needed}")
    print(f"rviz: {len(manager['Displays'])} displays, topics {shown}, fixed frame {manager['Global Options']['Fixed Frame']}")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
