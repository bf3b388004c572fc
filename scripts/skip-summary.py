#!/usr/bin/env python3
"""Counts and names every skipped test of a ctest run.

  scripts/skip-summary.py JUNIT.xml [GTEST_JSON_DIR]

JUNIT.xml is ctest's --output-junit: a test ctest did not run, or whose
output matched its SKIP_REGULAR_EXPRESSION (gtest_discover_tests sets one
for GTEST_SKIP), is "notrun"/"disabled" there. GTEST_JSON_DIR holds what
GTEST_OUTPUT=json:DIR/ made every gtest binary write, which also names a
GTEST_SKIP inside a ctest test that passed (a binary run whole by add_test).
The reason is the GTEST_SKIP message from the test's output. Prints "N tests
skipped" and one line per test with its reason; exits 0 (a skip is
reported, not failed).
"""
import json
import os
import sys
import xml.etree.ElementTree as ET


def gtest_skip_message(output):
    """The GTEST_SKIP() message in a test's output: the lines between
    "FILE:LINE: Skipped" and "[  SKIPPED ]"."""
    if not output:
        return ""
    lines, keep = [], False
    for line in output.splitlines():
        if keep:
            if line.startswith("[  SKIPPED ]"):
                break
            lines.append(line.strip())
        elif line.endswith(": Skipped"):
            keep = True
    return " ".join(l for l in lines if l)


def main() -> int:
    if len(sys.argv) not in (2, 3):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    skipped = {}  # name -> reason
    try:
        root = ET.parse(sys.argv[1]).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"skip-summary: cannot read {sys.argv[1]}: {e}", file=sys.stderr)
        return 1
    for case in root.iter("testcase"):
        status = case.get("status", "")
        node = case.find("skipped")
        if status in ("notrun", "disabled") or node is not None:
            out = case.find("system-out")
            reason = gtest_skip_message(out.text if out is not None else None)
            if not reason:
                reason = (node.get("message", "") if node is not None else "") or status
            skipped[case.get("name", "?")] = reason
    if len(sys.argv) == 3 and os.path.isdir(sys.argv[2]):
        for file in sorted(os.listdir(sys.argv[2])):
            if not file.endswith(".json"):
                continue
            try:
                with open(os.path.join(sys.argv[2], file)) as f:
                    report = json.load(f)
            except (OSError, ValueError):
                continue  # a binary killed mid-write; ctest reports it failed
            for suite in report.get("testsuites", []):
                for test in suite.get("testsuite", []):
                    if test.get("result") != "SKIPPED" and test.get("status") != "NOTRUN":
                        continue
                    name = f"{suite.get('name')}.{test.get('name')}"
                    # gtest's JSON has no skip message; ctest's output had it.
                    if name not in skipped:
                        skipped[name] = "GTEST_SKIP inside a test that ctest ran as one"
    print(f"{len(skipped)} test{'s' if len(skipped) != 1 else ''} skipped")
    for name in sorted(skipped):
        print(f"  skipped: {name}: {skipped[name]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
