#!/usr/bin/python3
"""Planner-profile tuning: an Optuna study whose every trial is a campaign (scripts/campaign.py).

    scripts/tune.py --storage sqlite:///results/study.db --study-name fastest_tune --trials 30
        [--base config/profiles/fastest.yaml] [--seeds 0:49] [--holdout-seeds 100000:100099]
        [--trials-dir results/tune] [--best-out results/tune/best_profile.yaml] [--report FILE.yaml]
        [--plots DIR] [--workers N | --scheduler tcp://HOST:8786] [--shard-size 5]
        [--pixel-noise PX --dropout P] [--max-time S]

Search space (SPACE below): the base profile with these keys replaced, each drawn uniformly by
Optuna's TPE sampler from its range (the ranges hold the fastest.yaml values):
    limits.v_max                    14 .. 19   m/s    speed limit of every sampled trajectory
    limits.a_max                    15 .. 30   m/s^2  acceleration limit
    time_allocation.nominal_speed    9 .. 15   m/s    v_m of T_i = alpha_i d_i / v_m
    gates.min_waypoint_distance    0.5 .. 1.5  m      a gate waypoint nearer than this is dropped
    short_horizon.max_deviation    0.6 .. 1.5  m      restart the short horizon from the drone beyond this
A new study's first trial is the base profile itself (the baseline every later trial is compared with).

Objective (minimised), over the training seeds (--seeds) of one trial:
    J = 1000 * (1 - completed / races) + median lap time of the completed races [s]
    (+ 300 s, the challenge's timeout, in place of the median when no race completes)
Completion comes first: one more completed race in 100 (1 %) is worth 10 s of median lap, more
than any lap-time gain a profile can make; between profiles that complete the same races, the faster
median lap wins.

Resumable: the study lives in --storage (SQLite: sqlite:///FILE); running the command again with the
same --study-name adds --trials more trials to it. The study remembers its base profile, training
seeds, noise settings and search space, and refuses to continue with different ones.

Held out: --holdout-seeds (disjoint from --seeds, never seen by the study) re-measure the best trial's
profile and the base profile in one campaign at the end.

Written:
  <trials-dir>/<study>/trial_NNNN/profile.yaml, races.csv   each trial's profile and its races
  --best-out FILE                                           the best trial's profile (a profile file)
  --report FILE (default <trials-dir>/<study>/report.yaml)  best vs base on the held-out seeds
  --plots DIR (default <trials-dir>/<study>)                optimization_history.png, param_importances.png
Parameter importances: Optuna's fANOVA (needs scikit-learn); without scikit-learn, the absolute
Spearman rank correlation of each parameter with J; with fewer than 2 completed trials, none.
Exit status 0, or 1 with a message on an error.
"""
import argparse
import collections
import copy
import importlib.util
import math
import os
import sys
import warnings

import pandas as pd
import yaml

import campaign

import matplotlib

matplotlib.use("Agg")
import optuna  # noqa: E402

SPACE = [  # (profile key, low, high)
    ("limits.v_max", 14.0, 19.0),
    ("limits.a_max", 15.0, 30.0),
    ("time_allocation.nominal_speed", 9.0, 15.0),
    ("gates.min_waypoint_distance", 0.5, 1.5),
    ("short_horizon.max_deviation", 0.6, 1.5),
]
NO_LAP = 300.0  # s, the challenge's timeout: the "median lap" of a trial that completes no race
DEFAULT_BASE = os.path.join(campaign.REPO, "config", "profiles", "fastest.yaml")


class TuneError(Exception):
    pass


def objective_value(df):
    """J = 1000 (1 - completed fraction) + median lap of the completed races (NO_LAP if none)."""
    done = df.outcome == "completed"
    laps = df.lap_time[done].dropna()
    median = float(laps.median()) if len(laps) else NO_LAP
    return float(1000.0 * (1.0 - done.mean()) + median), int(done.sum()), median


# ------------------------------------------------------------------------------------------- profiles
def load_profile(path):
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise TuneError(f"base profile {path}: {e}")
    if not isinstance(data, dict):
        raise TuneError(f"base profile {path}: not a YAML mapping")
    for key, _, _ in SPACE:
        group, name = key.split(".")
        if not isinstance(data.get(group), dict) or name not in data[group]:
            raise TuneError(f"base profile {path}: has no key {key} (the search space needs it)")
    return data


def base_params(profile):
    return {key: float(profile[key.split(".")[0]][key.split(".")[1]]) for key, _, _ in SPACE}


def write_profile(path, base, params, comment):
    data = copy.deepcopy(base)
    for key, value in params.items():
        group, name = key.split(".")
        data[group][name] = round(float(value), 4)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("".join(f"# {line}\n" for line in comment.splitlines()))
        yaml.safe_dump(data, f, sort_keys=False)
    return path


# ---------------------------------------------------------------------------------------------- plots
class RankCorrelationImportance(optuna.importance.BaseImportanceEvaluator):
    """|Spearman rank correlation| of each parameter with the objective, over the completed trials
    (used when scikit-learn, which Optuna's fANOVA needs, is not installed)."""

    def evaluate(self, study, params=None, *, target=None):
        trials = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        names = params if params is not None else sorted(set.intersection(*(set(t.params) for t in trials)))
        y = pd.Series([target(t) if target else t.value for t in trials]).rank()
        out = {}
        for n in names:
            r = pd.Series([t.params[n] for t in trials]).rank().corr(y)
            out[n] = abs(r) if math.isfinite(r) else 0.0
        return collections.OrderedDict(sorted(out.items(), key=lambda kv: -kv[1]))


def save_plots(study, folder):
    """optimization_history.png and param_importances.png; returns (files, messages)."""
    from optuna.visualization import matplotlib as vis
    os.makedirs(folder, exist_ok=True)
    files, notes = [], []
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    ax = vis.plot_optimization_history(study)
    files.append(os.path.join(folder, "optimization_history.png"))
    ax.figure.savefig(files[-1], dpi=120, bbox_inches="tight")
    matplotlib.pyplot.close(ax.figure)
    n = len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))
    if n < 2:
        notes.append(f"parameter importances skipped: they need at least 2 completed trials, the study has {n}")
        return files, notes
    evaluator = None  # fANOVA
    if importlib.util.find_spec("sklearn") is None:
        evaluator = RankCorrelationImportance()
        notes.append("parameter importances: |Spearman rank correlation| with the objective "
                     "(Optuna's fANOVA needs scikit-learn, Debian python3-sklearn, not installed)")
    try:
        ax = vis.plot_param_importances(study, evaluator=evaluator)
    except Exception as e:  # fANOVA fails on some small or degenerate studies
        notes.append(f"parameter importances skipped: {type(e).__name__}: {e}")
        return files, notes
    if evaluator is not None:
        ax.set_title("Parameter importances: |Spearman rank correlation| with the objective")
    files.append(os.path.join(folder, "param_importances.png"))
    ax.figure.savefig(files[-1], dpi=120, bbox_inches="tight")
    matplotlib.pyplot.close(ax.figure)
    return files, notes


# ---------------------------------------------------------------------------------------------- study
def open_study(args, base):
    """The study (created or loaded); checks that a loaded one was made with the same inputs."""
    identity = {"base": args.base, "seeds": args.seeds, "pixel_noise": args.pixel_noise,
                "dropout": args.dropout, "max_time": args.max_time,
                "space": [list(s) for s in SPACE], "objective": "1000 (1 - completed fraction) + median lap"}
    if args.storage.startswith("sqlite:///"):  # SQLite makes the file, not its folder
        os.makedirs(os.path.dirname(os.path.abspath(args.storage[len("sqlite:///"):])), exist_ok=True)
    try:
        study = optuna.create_study(study_name=args.study_name, storage=args.storage, direction="minimize",
                                    load_if_exists=True, sampler=optuna.samplers.TPESampler())
    except (ValueError, ImportError, optuna.exceptions.OptunaError) as e:
        raise TuneError(f"cannot open the study '{args.study_name}' in {args.storage}: {e}")
    except Exception as e:  # SQLAlchemy errors (a folder that does not exist, a locked file, ...)
        raise TuneError(f"cannot open the storage {args.storage}: {type(e).__name__}: {e}")
    known = study.user_attrs.get("identity")
    if known is None:
        study.set_user_attr("identity", identity)
        study.enqueue_trial(base_params(base))  # trial 0: the base profile
    elif known != identity:
        diff = {k: (known.get(k), v) for k, v in identity.items() if known.get(k) != v}
        raise TuneError(f"study '{args.study_name}' in {args.storage} was made with other settings "
                        f"(key: (study, now)): {diff}; use another --study-name")
    return study


def settings(args, profile, seeds, name):
    s = {"name": name, "seeds": seeds, "profile": profile}
    for k in ("pixel_noise", "dropout", "max_time"):
        if getattr(args, k) is not None:
            s[k] = getattr(args, k)
    return s


def make_objective(args, base, client, folder):
    def objective(trial):
        params = {key: trial.suggest_float(key, low, high) for key, low, high in SPACE}
        tdir = os.path.join(folder, f"trial_{trial.number:04d}")
        profile = write_profile(os.path.join(tdir, "profile.yaml"), base, params,
                                f"study {args.study_name}, trial {trial.number}: {args.base} with\n"
                                + "\n".join(f"  {k}: {v:.4f}" for k, v in params.items()))
        df = campaign.run_campaign([settings(args, profile, args.seeds, f"trial {trial.number}")], client,
                                   shard_size=args.shard_size, batch_racer=args.batch_racer, progress=False)
        campaign.write_table(df, os.path.join(tdir, "races.csv"))
        value, completed, median = objective_value(df)
        for k, v in (("completed", completed), ("races", len(df)), ("median_lap", median), ("profile", profile)):
            trial.set_user_attr(k, v)
        print(f"trial {trial.number}: J {value:.3f} ({completed}/{len(df)} completed, median lap {median:.3f} s); "
              + ", ".join(f"{k.split('.')[1]} {v:.3f}" for k, v in params.items()), flush=True)
        return value
    return objective


def holdout_block(df):
    c = campaign.counts(df)
    value, _, _ = objective_value(df)
    out = {k: c[k] for k in ("races", "completed", "all_gates", "collisions", "timeouts", "other")}
    for k in ("lap_min", "lap_median", "lap_max"):
        out[k] = None if math.isnan(c[k]) else round(c[k], 3)
    out["objective"] = round(value, 3)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--storage", required=True, help="Optuna storage, e.g. sqlite:///results/study.db")
    ap.add_argument("--study-name", required=True)
    ap.add_argument("--trials", type=int, default=20, help="trials to add in this run (default 20)")
    ap.add_argument("--base", default=DEFAULT_BASE, help="base profile (default config/profiles/fastest.yaml)")
    ap.add_argument("--seeds", default="0:49", help="training seeds (default 0:49)")
    ap.add_argument("--holdout-seeds", default="100000:100099", help="held-out seeds (default 100000:100099)")
    ap.add_argument("--trials-dir", default="results/tune",
                    help="trial folders go in DIR/<study> (default results/tune)")
    ap.add_argument("--best-out", help="best profile (default <trials-dir>/<study>/best_profile.yaml)")
    ap.add_argument("--report", help="report YAML (default <trials-dir>/<study>/report.yaml)")
    ap.add_argument("--plots", help="folder for the PNGs (default <trials-dir>/<study>)")
    ap.add_argument("--pixel-noise", type=float, help="beacon noise of every race [px]")
    ap.add_argument("--dropout", type=float, help="beacon dropout of every race")
    ap.add_argument("--max-time", type=float, help="race clock limit of every race [s]")
    ap.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    ap.add_argument("--scheduler", help="tcp://HOST:8786 of a running dask-scheduler")
    ap.add_argument("--connect-timeout", type=float, default=10.0)
    ap.add_argument("--shard-size", type=int, default=5, help="races per batch_racer call (default 5)")
    ap.add_argument("--batch-racer", default=campaign.DEFAULT_BATCH_RACER)
    args = ap.parse_args(argv)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        args.base = os.path.abspath(args.base)
        train, held = campaign.parse_seeds(args.seeds), campaign.parse_seeds(args.holdout_seeds)
        common = sorted(set(train) & set(held))
        if common:
            raise TuneError(f"--holdout-seeds {args.holdout_seeds} share {len(common)} seed(s) with --seeds "
                            f"{args.seeds} (first: {common[0]}); the held-out set must be disjoint")
        if args.trials < 0:
            raise TuneError(f"--trials {args.trials} must be >= 0")
        base = load_profile(args.base)
        folder = os.path.join(args.trials_dir, args.study_name)
        best_out = args.best_out or os.path.join(folder, "best_profile.yaml")
        report_path = args.report or os.path.join(folder, "report.yaml")
        study = open_study(args, base)
        if not args.scheduler and not campaign.check_binary(os.path.abspath(args.batch_racer)):
            raise TuneError(f"batch_racer not found or not executable: {args.batch_racer}")
        with campaign.connect(args.scheduler, args.workers, args.connect_timeout) as client:
            study.optimize(make_objective(args, base, client, folder), n_trials=args.trials)
            complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
            if not complete:
                raise TuneError(f"study '{args.study_name}' has no completed trial")
            best = study.best_trial
            write_profile(best_out, base, best.params,
                          f"Best of study {args.study_name} ({args.storage}): trial {best.number}, J {best.value:.3f}\n"
                          f"on seeds {args.seeds} ({best.user_attrs.get('completed')}/{best.user_attrs.get('races')} "
                          f"completed, median lap {best.user_attrs.get('median_lap', float('nan')):.3f} s).\n"
                          f"J = 1000 (1 - completed fraction) + median lap (scripts/tune.py). Base: {args.base}")
            df = campaign.run_campaign([settings(args, os.path.abspath(best_out), args.holdout_seeds, "best"),
                                        settings(args, args.base, args.holdout_seeds, "base")], client,
                                       shard_size=args.shard_size, batch_racer=args.batch_racer)
        campaign.write_table(df, os.path.join(folder, "holdout.csv"))
        plots, notes = save_plots(study, args.plots or folder)
    except (TuneError, campaign.CampaignError) as e:
        print(f"tune: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("tune: interrupted (the study keeps its finished trials; run again to continue)", file=sys.stderr)
        return 130
    report = {
        "study": args.study_name, "storage": args.storage, "completed_trials": len(complete),
        "objective": "J = 1000 * (1 - completed / races) + median lap of completed races [s] (minimised)",
        "base_profile": args.base, "training_seeds": args.seeds, "holdout_seeds": args.holdout_seeds,
        "best_trial": {"number": best.number, "objective_training": round(best.value, 3),
                       "params": {k: round(v, 4) for k, v in best.params.items()},
                       "profile": os.path.abspath(best_out)},
        "holdout": {"best": holdout_block(df[df.name == "best"]), "base": holdout_block(df[df.name == "base"])},
        "plots": plots, "notes": notes,
    }
    os.makedirs(os.path.dirname(os.path.abspath(report_path)), exist_ok=True)
    with open(report_path, "w") as f:
        yaml.safe_dump(report, f, sort_keys=False, width=110)
    for n in notes:
        print(f"tune: {n}")
    hb, hd = report["holdout"]["best"], report["holdout"]["base"]
    print(f"best trial {best.number} of {len(complete)}: J {best.value:.3f} on the training seeds {args.seeds}")
    for name, h in (("best", hb), ("base", hd)):
        lap = "-" if h["lap_median"] is None else f"{h['lap_median']:.3f} s"
        print(f"held out ({args.holdout_seeds}), {name}: {h['completed']}/{h['races']} completed, "
              f"{h['collisions']} collisions, median lap {lap}, J {h['objective']:.3f}")
    print(f"best profile: {best_out}\nreport: {report_path}\nplots: {', '.join(plots)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
