#!/usr/bin/env python3
"""The Python tools read course files as the C++ core does: for every course of config/courses/ the
gate corners of scripts/course_file.py equal print_gates --course (the C++ loader's nominal gates), the
race order covers every lap, and the README's and the format's examples load.

  test_course_file.py [--junit FILE]"""
import glob
import os
import re
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.realpath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "campaign"))
sys.path.insert(0, os.path.join(REPO, "scripts"))
from campaign_testing import BATCH_RACER, main  # noqa: E402

import course_file  # noqa: E402
import yaml  # noqa: E402

def tool(name):
    return os.path.join(os.path.dirname(BATCH_RACER), name)


COURSES = sorted(glob.glob(os.path.join(REPO, "config", "courses", "*.yaml")))


class CourseFiles(unittest.TestCase):
    def test_library_has_the_four_courses(self):
        names = {os.path.basename(c)[:-5] for c in COURSES}
        self.assertTrue({"alphapilot_final", "figure_eight", "split_s", "slalom"} <= names, names)

    def test_python_corners_equal_the_cpp_loader(self):
        for path in COURSES:
            _, _, order, gates, laps = course_file.load(path)
            out = subprocess.run([tool("print_gates"), "--course", path], capture_output=True, text=True, check=True)
            cpp = yaml.safe_load(out.stdout)
            self.assertEqual(set(cpp), set(gates), path)
            for name, corners in gates.items():
                for a, b in zip(corners, cpp[name]["location"]):
                    for i in range(3):
                        self.assertAlmostEqual(a[i], b[i], places=5, msg="%s %s" % (path, name))
            self.assertEqual(len(order) % laps, 0)

    def test_the_readme_and_format_examples_load(self):
        for doc, heading in (("README.md", "## Courses"), (os.path.join("config", "courses", "README.md"), "")):
            with open(os.path.join(REPO, doc)) as f:
                text = f.read()
            text = text[text.index(heading):] if heading else text
            example = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
            path = "/tmp/dr_test_example_course.yaml"
            with open(path, "w") as f:
                f.write(example)
            r = subprocess.run([tool("print_gates"), "--course", path], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, "%s example: %s" % (doc, r.stderr))
            self.assertGreaterEqual(len(yaml.safe_load(r.stdout)), 3)

    def test_a_broken_course_is_refused_with_its_key(self):
        bad = "/tmp/dr_test_broken_course.yaml"
        with open(bad, "w") as f:
            f.write("course:\n  name: b\n  start: {position: [0, 0, 2]}\n  order: [A, Q]\n"
                    "  gates:\n    A: {center: [10, 0, 2], size: [2, 2]}\n")
        with self.assertRaises(course_file.CourseError):
            course_file.load(bad)
        r = subprocess.run([tool("print_gates"), "--course", bad], capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn("order", r.stderr)
        self.assertIn("'Q'", r.stderr)


if __name__ == "__main__":
    main(__name__)
