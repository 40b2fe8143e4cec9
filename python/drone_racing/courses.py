"""Courses: a course file (config/courses format), the AlphaPilot final course (FlightGoggles' files, found as
the tools find them), and tracks drawn by the track generator (scripts/generate_tracks.py) from a family and a seed."""
import importlib.util
import os
import tempfile

from . import core


def load(path=None, data_dir=""):
    """The course file at `path`; None: the default, the AlphaPilot final course (data_dir: FlightGoggles' data
    folder, else $DR_ALPHAPILOT_DATA or ../shared/alphapilot). A bad file raises core.ConfigError (a ValueError)."""
    return core.Course.load(path or core.default_course_file(), data_dir or "")


def _generator():
    path = os.path.join(core.repository_root(), "scripts", "generate_tracks.py")
    spec = importlib.util.spec_from_file_location("generate_tracks", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def families():
    """The track generator's families: name -> one line describing it."""
    return {name: spec["doc"] for name, spec in _generator().FAMILIES.items()}


def generate(family, seed):
    """The track of `family` drawn from `seed` (the same file `generate_tracks.py --family F --seeds S` writes)."""
    gen = _generator()
    if family not in gen.FAMILIES:
        raise ValueError(f"unknown track family '{family}' (one of {', '.join(gen.FAMILIES)})")
    if not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    text = gen.to_yaml(gen.draw(family, seed))
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(text)
    try:
        return core.Course.load(f.name)
    finally:
        os.unlink(f.name)
