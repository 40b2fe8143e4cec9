"""Shared by the campaign tests: paths, a runner for the scripts, and main() that runs a test file's
unittest cases and writes a JUnit XML file when given --junit FILE (for catkin_run_tests_target)."""
import os
import subprocess
import sys
import time
import unittest
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
PY = "/usr/bin/python3"
BATCH_RACER = os.path.join(ROOT, ".ws", "devel", "lib", "drone_racing", "batch_racer")
PROFILES = os.path.join(ROOT, "config", "profiles")
ENV = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
sys.path.insert(0, SCRIPTS)


def script(name, *args, timeout=300, **kw):
    """Runs scripts/<name> with /usr/bin/python3; returns the CompletedProcess (text output)."""
    return subprocess.run([PY, os.path.join(SCRIPTS, name), *args], capture_output=True, text=True,
                          env=ENV, timeout=timeout, **kw)


def serial_races(csv_path, *args):
    """The reference: batch_racer --jobs 1 --csv on the same races, as a pandas DataFrame."""
    import campaign
    p = subprocess.run([BATCH_RACER, *args, "--jobs", "1", "--csv", csv_path, "--quiet"],
                       capture_output=True, text=True, env=ENV)
    if p.returncode not in (0, 3):
        raise AssertionError(f"batch_racer failed ({p.returncode}): {p.stderr}")
    with open(csv_path) as f:
        return campaign.read_races(f.read())


class _Result(unittest.TextTestResult):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.cases = []  # (test, seconds, kind or None, text)
        self._t0 = 0.0

    def startTest(self, test):
        self._t0 = time.monotonic()
        super().startTest(test)

    def _add(self, test, kind, text=""):
        self.cases.append((test, time.monotonic() - self._t0, kind, text))

    def addSuccess(self, test):
        super().addSuccess(test)
        self._add(test, None)

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._add(test, "failure", self._exc_info_to_string(err, test))

    def addError(self, test, err):
        super().addError(test, err)
        self._add(test, "error", self._exc_info_to_string(err, test))

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._add(test, "skipped", reason)


def write_junit(path, name, result, seconds):
    suite = ET.Element("testsuite", name=name, tests=str(len(result.cases)),
                       failures=str(len(result.failures)), errors=str(len(result.errors)),
                       skipped=str(len(result.skipped)), time=f"{seconds:.3f}")
    for test, t, kind, text in result.cases:
        case = ET.SubElement(suite, "testcase", classname=f"{name}.{type(test).__name__}",
                             name=test.id().split(".")[-1], time=f"{t:.3f}")
        if kind:
            ET.SubElement(case, kind, message=text.strip().splitlines()[-1] if text.strip() else kind).text = text
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def main(module_name):
    """unittest main for a test file: [--junit FILE] [unittest names...]. Exit 0 if all passed."""
    argv = sys.argv[1:]
    junit = None
    if "--junit" in argv:
        i = argv.index("--junit")
        junit = argv[i + 1]
        del argv[i:i + 2]
    module = sys.modules[module_name]
    loader = unittest.TestLoader()
    suite = loader.loadTestsFromNames(argv, module) if argv else loader.loadTestsFromModule(module)
    t0 = time.monotonic()
    result = unittest.TextTestRunner(resultclass=_Result, verbosity=2).run(suite)
    name = os.path.splitext(os.path.basename(module.__file__))[0]
    if junit:
        write_junit(junit, name, result, time.monotonic() - t0)
    sys.exit(0 if result.wasSuccessful() else 1)
