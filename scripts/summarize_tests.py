#!/usr/bin/env python3
"""Reads the JUnit XML files that gtest and rostest wrote and prints one line per
failed test case, a per-file count, and the closing line 'N passed, N failed'.
Exits 1 if anything failed, errored, or if no test ran at all."""
import glob
import os
import sys
import xml.etree.ElementTree as ET

root = sys.argv[1]
files = sorted(glob.glob(os.path.join(root, "**", "*.xml"), recursive=True))
passed = failed = skipped = 0
for f in files:
    try:
        tree = ET.parse(f)
    except ET.ParseError as e:
        print(f"[test] unreadable result file {f}: {e}")
        failed += 1
        continue
    fp = ff = 0
    for case in tree.iter("testcase"):
        bad = case.find("failure") is not None or case.find("error") is not None
        if case.find("skipped") is not None or case.get("status") == "notrun":
            skipped += 1
        elif bad:
            ff += 1
            msg = (case.find("failure") if case.find("failure") is not None else case.find("error"))
            text = (msg.get("message") or msg.text or "").strip().splitlines()
            print(f"[test] FAILED {case.get('classname')}.{case.get('name')}: {text[0] if text else ''}")
        else:
            fp += 1
    # rostest reports a test node that never ran as an error at suite level
    for suite in tree.iter("testsuite"):
        if int(suite.get("errors", 0) or 0) > 0 and ff == 0 and fp == 0:
            ff += 1
            print(f"[test] ERROR in {os.path.basename(f)}: suite reports errors")
    if os.path.basename(f).startswith("rostest-"):
        # rostest's own file repeats each test node's rosunit file: count only its failures
        # (a test node that crashed before writing its results shows up here alone).
        fp = 0
    passed += fp
    failed += ff
    print(f"[test] {os.path.basename(f)}: {fp} passed, {ff} failed")
if passed + failed == 0:
    print("[test] no test results found")
    print("0 passed, 1 failed")
    sys.exit(1)
line = f"{passed} passed, {failed} failed"
if skipped:
    line += f", {skipped} skipped"
print(line)
sys.exit(1 if failed else 0)
