#!/usr/bin/python3
"""Campaign runner: many batch_racer races sharded over Dask distributed workers, one results table.

    scripts/campaign.py --seeds 0:199 --profile config/profiles/generalist.yaml --out results/campaign.csv
        [--workers 2] [--shard-size 10] [--pixel-noise 1 --dropout 0.1] [--gates-dir DIR]
        [--scheduler tcp://HOST:8786] [--batch-racer PATH] [--settings FILE.yaml]

A campaign is a list of settings entries; each entry is one batch_racer configuration and its races:
  name         label of the entry in the table (default: its index)
  seeds        "A:B" (inclusive), "a,b,c", an int or a list of ints   } one of the two; default seeds 0:9
  gates_dir    a folder of gate_locations_*.yaml / perturbed_gates_*  } (flown as batch_racer --gates-dir)
  course       a course file (batch_racer --course; default the AlphaPilot final course)
  courses      a folder of course files (batch_racer --courses, e.g. scripts/generate_tracks.py's): every
               track flown with every draw of seeds (or every file of gates_dir); shards hold whole tracks
  profile, perception, controller, estimator, pixel_noise, dropout, mislabel, noise_seed, max_time, data:
               passed to batch_racer as --profile, --perception, ... (unset: batch_racer's default)
The command line makes one entry from its flags; --settings FILE.yaml gives a YAML list of entries
instead. Relative paths are taken from the current folder and sent to the workers as absolute paths
(every host must see the same files at the same paths).

Each entry's races are cut into shards of --shard-size races; a shard is one call of
`batch_racer ... --jobs 1 --csv TMP --quiet` on a worker. Without --scheduler the workers are a
LocalCluster on this machine (--workers processes, default one per core, one thread each); with
--scheduler they are the dask-workers of that scheduler (see docs/campaigns.md).

A worker that dies mid-shard loses no race: Dask re-runs its shards elsewhere. Every shard records
its start in a distributed Queue on the scheduler before it runs batch_racer, so the table's
`attempts` column counts the runs of each shard (> 1: re-run after a lost worker).

Output (--out FILE.csv, pandas-readable): one row per race, batch_racer's --csv columns, then
  settings (entry index), name, gates_dir, max_time, shard, attempts, worker (the Dask worker address
  that produced the row). Rows are in entry order, then race order.
Progress on stderr: one line per update (done/total races, races per minute, ETA).
Summary on stdout at the end. Exit status: 0 all races completed, 3 some did not, 1 on an error
(missing binary, batch_racer refusing a setting, unreachable scheduler, ...: the message says what).

Library use (scripts/tune.py): run_campaign(settings_list, client=..., ...) -> pandas.DataFrame,
connect(...) -> Dask client, summary(df) -> text.
"""
import argparse
import contextlib
import io
import logging
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid

import pandas as pd
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
DEFAULT_BATCH_RACER = os.path.join(REPO, ".ws", "devel", "lib", "drone_racing", "batch_racer")

# settings key -> batch_racer flag (the keys that are passed through unchanged)
FLAGS = {"profile": "--profile", "perception": "--perception", "controller": "--controller",
         "estimator": "--estimator", "pixel_noise": "--pixel-noise", "dropout": "--dropout",
         "mislabel": "--mislabel", "noise_seed": "--noise-seed", "max_time": "--max-time", "data": "--data",
         "course": "--course", "bound_scale": "--bound-scale"}
PATH_KEYS = ("profile", "perception", "data", "gates_dir", "course", "courses")
SETTING_KEYS = {"name", "seeds", "gates_dir", "courses"} | set(FLAGS)
# batch_racer --csv columns that are text (the rest are numbers; 'nan' is a missing number)
TEXT_COLUMNS = {c: str for c in ("race", "kind", "file", "controller", "estimator", "profile", "perception",
                                  "outcome", "collision_with", "gate_times", "name", "gates_dir", "worker", "course",
                                  "family", "failure", "failure_gate", "failure_role", "failure_side")}
EXTRA_COLUMNS = ["settings", "name", "gates_dir", "max_time", "shard", "attempts", "worker"]


class CampaignError(Exception):
    """A campaign cannot run or finish; the message says what and where."""


# ------------------------------------------------------------------------------------------- settings
def parse_seeds(value):
    """"A:B" (inclusive), "a,b,c", an int or a list of ints -> list of ints >= 0."""
    try:
        if isinstance(value, int):
            seeds = [value]
        elif isinstance(value, (list, tuple)):
            seeds = [int(v) for v in value]
        elif ":" in str(value):
            a, b = (int(v) for v in str(value).split(":"))
            seeds = list(range(a, b + 1))
        else:
            seeds = [int(v) for v in str(value).split(",")]
    except (TypeError, ValueError):
        raise CampaignError(f"seeds '{value}' is not A:B, a,b,c or a list of integers")
    if not seeds or min(seeds) < 0:
        raise CampaignError(f"seeds '{value}' is empty or has a negative seed")
    return seeds


def gate_files(folder):
    """The races batch_racer --gates-dir flies, in its order: gate_locations_*.yaml if the folder has
    any, else perturbed_gates_*.yaml; sorted by name."""
    if not os.path.isdir(folder):
        raise CampaignError(f"gates_dir {folder} is not a folder")
    names = sorted(n for n in os.listdir(folder) if n.endswith(".yaml"))
    files = [n for n in names if n.startswith("gate_locations")] or \
            [n for n in names if n.startswith("perturbed_gates")]
    if not files:
        raise CampaignError(f"gates_dir {folder} has no gate_locations_*.yaml or perturbed_gates_*.yaml")
    return [os.path.join(folder, n) for n in files]


def normalise(settings, index):
    """One settings entry, checked, with absolute paths and its race list ('seeds' or 'files')."""
    if not isinstance(settings, dict):
        raise CampaignError(f"settings entry {index} is not a mapping: {settings!r}")
    unknown = set(settings) - SETTING_KEYS
    if unknown:
        raise CampaignError(f"settings entry {index}: unknown key(s) {sorted(unknown)}; "
                            f"known: {sorted(SETTING_KEYS)}")
    s = {k: v for k, v in settings.items() if v is not None}
    if "seeds" in s and "gates_dir" in s:
        raise CampaignError(f"settings entry {index}: give seeds or gates_dir, not both")
    for k in PATH_KEYS:
        if k in s:
            s[k] = os.path.abspath(os.path.expanduser(str(s[k])))
    s["name"] = str(s.get("name", index))
    if "course" in s and "courses" in s:
        raise CampaignError(f"settings entry {index}: give course or courses, not both")
    if "gates_dir" in s:
        s["files"] = gate_files(s["gates_dir"])
    else:
        s["seeds"] = parse_seeds(s.get("seeds", "0:9"))
    if "courses" in s:
        if not os.path.isdir(s["courses"]):
            raise CampaignError(f"settings entry {index}: courses {s['courses']} is not a folder")
        s["course_files"] = sorted(os.path.join(s["courses"], n) for n in os.listdir(s["courses"]) if n.endswith(".yaml"))
        if not s["course_files"]:
            raise CampaignError(f"settings entry {index}: courses {s['courses']} has no course file (*.yaml)")
    return s


def shards_of(settings_list, shard_size):
    """Cut every entry's races into shards: a list of dicts that run_shard() takes."""
    if shard_size < 1:
        raise CampaignError(f"shard size {shard_size} must be >= 1")
    shards = []
    for index, raw in enumerate(settings_list):
        s = normalise(raw, index)
        args = []
        for key, flag in FLAGS.items():
            if key in s:
                args += [flag, str(s[key])]
        races = s.get("seeds") or s["files"]
        tracks = s.get("course_files", [None])
        per = max(1, shard_size // len(races)) if "course_files" in s else 1  # whole tracks in a shard
        for t0 in range(0, len(tracks), per):
            part_tracks = tracks[t0:t0 + per] if "course_files" in s else None
            step = len(races) if part_tracks else shard_size
            for start in range(0, len(races), step):
                part = races[start:start + step]
                shards.append({"shard": len(shards), "settings": index, "name": s["name"], "args": args,
                               "n": len(part) * (len(part_tracks) if part_tracks else 1),
                               "seeds": part if "seeds" in s else None, "files": None if "seeds" in s else part,
                               "courses": part_tracks, "gates_dir": s.get("gates_dir", ""),
                               "max_time": s.get("max_time", float("nan"))})
    if not shards:
        raise CampaignError("the campaign has no settings entry")
    return shards


# ------------------------------------------------------------------------------------- on the worker
def read_races(text):
    """A batch_racer --csv table (or a campaign table) from its text: text columns stay text ('' when
    empty), 'nan' is a missing number."""
    return pd.read_csv(io.StringIO(text), dtype=TEXT_COLUMNS, keep_default_na=False, na_values=["nan"])


def read_table(path):
    """A campaign table written by campaign.py --out (or batch_racer --csv)."""
    try:
        with open(path) as f:
            return read_races(f.read())
    except (OSError, ValueError, pd.errors.ParserError) as e:
        raise CampaignError(f"{path}: cannot read the table: {e}")


def worker_name():
    try:
        from distributed import get_worker
        return get_worker().address
    except ValueError:  # not inside a Dask worker (a direct call)
        return socket.gethostname()


def run_shard(shard, batch_racer, queue_name):
    """Runs one shard's races with batch_racer (on a Dask worker). Returns {'csv': text, 'worker': ...}
    or {'error': message} (returned, not raised, so that the client sees a plain message)."""
    if queue_name:
        from distributed import Queue
        Queue(queue_name).put(shard["shard"])  # the start of this attempt, counted by the client
    worker = worker_name()
    with tempfile.TemporaryDirectory(prefix="campaign_shard_") as tmp:
        csv_path = os.path.join(tmp, "races.csv")
        if shard["seeds"] is not None:
            races = ["--seeds", ",".join(str(s) for s in shard["seeds"])]
        else:  # a folder with links to this shard's files only (batch_racer flies a whole folder)
            folder = os.path.join(tmp, "gates")
            os.mkdir(folder)
            for f in shard["files"]:
                os.symlink(f, os.path.join(folder, os.path.basename(f)))
            races = ["--gates-dir", folder]
        if shard.get("courses"):  # the same for this shard's tracks
            folder = os.path.join(tmp, "courses")
            os.mkdir(folder)
            for f in shard["courses"]:
                os.symlink(f, os.path.join(folder, os.path.basename(f)))
            races += ["--courses", folder]
        cmd = [batch_racer] + races + shard["args"] + ["--jobs", "1", "--csv", csv_path, "--quiet"]
        env = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, env=env)
        except OSError as e:
            return {"error": f"cannot run {batch_racer} on {worker}: {e}"}
        if p.returncode not in (0, 3):  # 3: some races did not complete, a normal result
            how = (f"was killed by signal {-p.returncode} ({signal.Signals(-p.returncode).name})"
                   if p.returncode < 0 else f"exited with {p.returncode}")
            return {"error": f"batch_racer {how} on {worker} (shard {shard['shard']}, "
                             f"settings '{shard['name']}'): {p.stderr.strip() or p.stdout.strip()[-2000:]}\n"
                             f"  command: {' '.join(cmd)}"}
        try:
            with open(csv_path) as f:
                text = f.read()
        except OSError as e:
            return {"error": f"batch_racer wrote no table on {worker} (shard {shard['shard']}): {e}"}
    return {"csv": text, "worker": worker}


def check_binary(path):
    return os.path.isfile(path) and os.access(path, os.X_OK)


# ------------------------------------------------------------------------------------------ the client
@contextlib.contextmanager
def connect(scheduler=None, workers=None, timeout=10.0):
    """A Dask client: of the scheduler at `scheduler` (tcp://HOST:PORT), else of a LocalCluster of
    `workers` processes (default: one per core) with one thread each. Closed on exit."""
    from distributed import Client, LocalCluster
    if scheduler:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, ValueError) as e:
            raise CampaignError(f"cannot reach the Dask scheduler at {scheduler} within {timeout:g} s: {e}")
        try:
            yield client
        finally:
            client.close()
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise CampaignError(f"--workers {n} must be >= 1")
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


class Progress:
    """One text line on stderr per update: done/total races, races per minute, ETA. At most one line
    every `interval` seconds, and the last one; on a terminal it rewrites the line in place."""

    def __init__(self, total, enabled=True, interval=5.0, stream=sys.stderr):
        self.total, self.enabled, self.stream = total, enabled, stream
        self.tty = enabled and stream.isatty()
        self.interval = 0.5 if self.tty else interval
        self.t0 = time.monotonic()
        self.last = -1e9

    def update(self, done):
        now = time.monotonic()
        if not self.enabled or (now - self.last < self.interval and done < self.total):
            return
        self.last = now
        el = max(now - self.t0, 1e-9)
        rate = done / el * 60.0
        eta = f"{(self.total - done) / (done / el):.0f} s" if done else "-"
        line = f"campaign: {done}/{self.total} races, {rate:.1f} races/min, ETA {eta}"
        self.stream.write(("\r" + line + ("\n" if done >= self.total else "")) if self.tty else line + "\n")
        self.stream.flush()


def run_campaign(settings_list, client=None, scheduler=None, workers=None, shard_size=10,
                 batch_racer=DEFAULT_BATCH_RACER, progress=True, timeout=10.0):
    """Flies every race of `settings_list` (a list of settings dicts, see the module text) on Dask
    and returns one row per race (pandas.DataFrame). Uses `client` if given, else connect()s with
    `scheduler` / `workers`. Raises CampaignError on any error."""
    shards = shards_of(settings_list, shard_size)
    batch_racer = os.path.abspath(batch_racer)
    if client is not None:
        return _run(client, shards, batch_racer, progress, timeout)
    if not scheduler and not check_binary(batch_racer):  # before starting local workers
        raise CampaignError(f"batch_racer not found or not executable: {batch_racer} (build with "
                            "scripts/build.sh, or give --batch-racer PATH)")
    with connect(scheduler, workers, timeout) as c:
        return _run(c, shards, batch_racer, progress, timeout)


def _run(client, shards, batch_racer, progress, timeout):
    import cloudpickle
    from distributed import Queue, as_completed
    if __name__ != "__main__":  # imported (tune.py): send this module's code, workers need not import it
        cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        client.wait_for_workers(1, timeout=max(timeout, 30.0))
    except (TimeoutError, OSError) as e:
        raise CampaignError(f"the Dask scheduler {client.scheduler.address} has no workers: {e}")
    missing = sorted(w for w, ok in client.run(check_binary, batch_racer).items() if not ok)
    if missing:
        raise CampaignError(f"batch_racer not found or not executable at {batch_racer} on worker(s) "
                            f"{', '.join(missing)} (each host needs the same build at the same path, "
                            "or give --batch-racer PATH)")
    queue_name = f"campaign-{uuid.uuid4().hex}"
    starts = Queue(queue_name, client=client)
    total = sum(s["n"] for s in shards)
    bar = Progress(total, progress)
    t0 = time.monotonic()
    futures = {client.submit(run_shard, s, batch_racer, queue_name, key=f"{queue_name}-shard-{s['shard']}",
                             pure=False): s for s in shards}
    results, done = {}, 0
    try:
        bar.update(0)
        for fut in as_completed(futures):
            shard = futures[fut]
            try:
                r = fut.result()
            except Exception as e:  # KilledWorker (lost with its worker too often), or a Dask failure
                raise CampaignError(f"shard {shard['shard']} (settings '{shard['name']}') failed on Dask: "
                                    f"{type(e).__name__}: {e}")
            if "error" in r:
                raise CampaignError(r["error"])
            results[shard["shard"]] = r
            done += shard["n"]
            bar.update(done)
    finally:
        for fut in futures:
            fut.cancel()
    wall = time.monotonic() - t0
    attempts = {}
    for s in (starts.get(batch=True) if starts.qsize() else []):
        attempts[s] = attempts.get(s, 0) + 1
    frames = []
    for shard in shards:
        df = read_races(results[shard["shard"]]["csv"])
        if shard["files"] is not None:  # the table names the shard's links: give back the real files
            real = {os.path.basename(f): f for f in shard["files"]}
            df["file"] = [real.get(os.path.basename(f), f) for f in df["file"]]
        if len(df) != shard["n"]:
            raise CampaignError(f"shard {shard['shard']}: batch_racer wrote {len(df)} rows for {shard['n']} races")
        for col in EXTRA_COLUMNS:
            df[col] = shard[col] if col in shard else ""
        df["attempts"] = attempts.get(shard["shard"], 1)
        df["worker"] = results[shard["shard"]]["worker"]
        frames.append(df)
    table = pd.concat(frames, ignore_index=True)
    table.attrs["wall_time"] = wall
    table.attrs["workers"] = len(client.scheduler_info()["workers"])
    return table


# ----------------------------------------------------------------------------------------- reporting
def counts(df):
    out = {"races": len(df), "completed": int((df.outcome == "completed").sum()),
           "all_gates": int(((df.outcome == "completed") & (df.all_gates == 1)).sum()),
           "collisions": int((df.outcome == "collision").sum()), "timeouts": int((df.outcome == "timeout").sum())}
    out["other"] = out["races"] - out["completed"] - out["collisions"] - out["timeouts"]
    laps = df.lap_time[df.outcome == "completed"].dropna()
    out["lap_min"], out["lap_median"], out["lap_max"] = (
        (float(laps.min()), float(laps.median()), float(laps.max())) if len(laps) else (float("nan"),) * 3)
    return out


def summary(df):
    """batch_racer-like summary of a campaign table (over all entries, then per entry if several)."""
    def line(c):
        share = 100.0 * c["completed"] / c["races"] if c["races"] else 0.0
        s = (f"{c['races']} races: {c['completed']} completed ({share:.1f} %; {c['all_gates']} with every gate), "
             f"{c['collisions']} collisions, {c['timeouts']} timeouts, {c['other']} other")
        if c["completed"]:
            s += f"; lap min {c['lap_min']:.3f} s, median {c['lap_median']:.3f} s, max {c['lap_max']:.3f} s"
        return s

    lines = [f"summary: {line(counts(df))}"]
    if df["settings"].nunique() > 1:
        for (k, name), part in df.groupby(["settings", "name"], sort=True):
            lines.append(f"  settings {k} ({name}): {line(counts(part))}")
    rerun = df[df.attempts > 1].drop_duplicates("shard")
    if len(rerun):
        lines.append(f"re-run after a lost worker: {len(rerun)} shard(s) "
                     f"({int((df.attempts > 1).sum())} races), no race lost")
    wall = df.attrs.get("wall_time")
    if wall:
        lines.append(f"wall time {wall:.1f} s: {len(df) / wall * 60.0:.1f} races per minute on "
                     f"{df.attrs.get('workers', '?')} workers")
    return "\n".join(lines)


def write_table(df, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    df.to_csv(path, index=False, na_rep="nan")


# ---------------------------------------------------------------------------------------------- main
def settings_from_args(args):
    if args.settings:
        single = [k for k in ("seeds", "gates_dir", "courses", *FLAGS) if getattr(args, k) is not None]
        if single:
            raise CampaignError(f"--settings {args.settings} replaces the race flags; drop "
                                + ", ".join("--" + k.replace("_", "-") for k in single))
        try:
            with open(args.settings) as f:
                entries = yaml.safe_load(f)
        except (OSError, yaml.YAMLError) as e:
            raise CampaignError(f"--settings {args.settings}: {e}")
        if not isinstance(entries, list):
            raise CampaignError(f"--settings {args.settings}: expected a YAML list of settings entries")
        return entries
    return [{k: getattr(args, k) for k in ("seeds", "gates_dir", "courses", *FLAGS) if getattr(args, k) is not None}]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="results table (CSV)")
    ap.add_argument("--seeds", help="A:B (inclusive) or a,b,c (default 0:9)")
    ap.add_argument("--gates-dir", help="folder of gate_locations_*.yaml or perturbed_gates_*.yaml")
    ap.add_argument("--course", help="course file (default: the AlphaPilot final course)")
    ap.add_argument("--courses", help="folder of course files: every track with every draw")
    ap.add_argument("--bound-scale", type=float, help="draws within this multiple of each gate's bound")
    ap.add_argument("--profile", help="planner profile YAML (batch_racer's default: config/profiles/generalist.yaml)")
    ap.add_argument("--perception", help="perception YAML")
    ap.add_argument("--controller", choices=["geometric", "small_angle"])
    ap.add_argument("--estimator", choices=["pose_differencing", "ekf", "vio"])
    ap.add_argument("--pixel-noise", type=float)
    ap.add_argument("--dropout", type=float)
    ap.add_argument("--mislabel", type=float)
    ap.add_argument("--noise-seed", type=int)
    ap.add_argument("--max-time", type=float, help="race clock limit [s]")
    ap.add_argument("--data", help="AlphaPilot data folder")
    ap.add_argument("--settings", help="YAML list of settings entries (instead of the race flags above)")
    ap.add_argument("--shard-size", type=int, default=10, help="races per batch_racer call (default 10)")
    ap.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    ap.add_argument("--scheduler", help="tcp://HOST:8786 of a running dask-scheduler (default: local workers)")
    ap.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
    ap.add_argument("--batch-racer", default=DEFAULT_BATCH_RACER, help=f"(default {DEFAULT_BATCH_RACER})")
    ap.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    args = ap.parse_args(argv)
    try:
        if args.scheduler and args.workers:
            raise CampaignError("--workers is for local workers; with --scheduler the cluster has its own")
        out_dir = os.path.dirname(os.path.abspath(args.out))
        try:  # before the campaign, not after it
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise CampaignError(f"--out {args.out}: cannot make its folder: {e}")
        if os.path.isdir(args.out):
            raise CampaignError(f"--out {args.out} is a folder; give a file name (FILE.csv)")
        if not os.access(out_dir, os.W_OK):
            raise CampaignError(f"--out {args.out}: cannot write in {out_dir}")
        df = run_campaign(settings_from_args(args), scheduler=args.scheduler, workers=args.workers,
                          shard_size=args.shard_size, batch_racer=args.batch_racer,
                          progress=not args.no_progress, timeout=args.connect_timeout)
    except CampaignError as e:
        print(f"campaign: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("campaign: interrupted", file=sys.stderr)
        return 130
    try:
        write_table(df, args.out)
    except OSError as e:
        print(f"campaign: error: --out {args.out}: {e}", file=sys.stderr)
        return 1
    print(summary(df))
    print(f"table: {args.out}")
    return 0 if (df.outcome == "completed").all() else 3


if __name__ == "__main__":
    sys.exit(main())
