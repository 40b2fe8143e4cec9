"""Where FlightGoggles' AlphaPilot data lives (never copied into this repository): the same rule as
the C++ core's alphapilotDataDir(): a given folder, else $DR_ALPHAPILOT_DATA, else
<repository root>/../shared/alphapilot."""
import os

REPO = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
DEFAULT = os.path.realpath(os.path.join(REPO, "..", "shared", "alphapilot"))


def data_dir(given=""):
    env = os.environ.get("DR_ALPHAPILOT_DATA", "")
    d = given or env or DEFAULT
    if os.path.isfile(os.path.join(d, "challenge_final.yaml")):
        return d
    raise SystemExit(f"AlphaPilot data not found: '{d}' has no challenge_final.yaml (tried: given folder "
                     f"'{given}', DR_ALPHAPILOT_DATA='{env}', default '{DEFAULT}'). Point the stack at "
                     "FlightGoggles' AlphaPilot files with DR_ALPHAPILOT_DATA=DIR or --data DIR")


def data_file(path, given=""):
    """An absolute path is kept; a relative one is taken inside the data folder."""
    return path if os.path.isabs(path) else os.path.join(data_dir(given), path)
