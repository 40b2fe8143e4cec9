#!/usr/bin/python3
"""scripts/tune.py end to end: a 3-trial study (3 training races per trial, 2 held-out seeds) writes
each trial's profile and races, the best profile (which batch_racer accepts), the plots and a report
of best vs base on the held-out seeds; running it again continues the same study.

    /usr/bin/python3 test/campaign/test_tune.py [--junit FILE]
"""
import os
import subprocess
import tempfile
import unittest

import optuna
import yaml

import campaign_testing as ct
import campaign  # noqa: E402 (scripts/, put on sys.path by campaign_testing)
import tune  # noqa: E402


class Study(unittest.TestCase):
    def test_three_trials_then_resume(self):
        with tempfile.TemporaryDirectory(prefix="test_tune_") as tmp:
            storage = f"sqlite:///{tmp}/db/study.db"
            best = os.path.join(tmp, "best.yaml")
            args = ["--storage", storage, "--study-name", "t", "--seeds", "0:2", "--holdout-seeds", "100000:100001",
                    "--trials-dir", tmp, "--best-out", best, "--workers", "2", "--shard-size", "2",
                    "--max-time", "40"]
            p = ct.script("tune.py", *args, "--trials", "3")
            self.assertEqual(p.returncode, 0, p.stderr)
            folder = os.path.join(tmp, "t")

            study = optuna.load_study(study_name="t", storage=storage)
            trials = study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))
            self.assertEqual(len(trials), 3)
            base = tune.base_params(tune.load_profile(tune.DEFAULT_BASE))
            self.assertEqual(trials[0].params, base, "trial 0 is the base profile")
            for t in trials:  # each trial: its profile, its races, J by the documented formula
                tdir = os.path.join(folder, f"trial_{t.number:04d}")
                with open(os.path.join(tdir, "profile.yaml")) as f:
                    prof = yaml.safe_load(f)
                for key, value in t.params.items():
                    group, name = key.split(".")
                    self.assertAlmostEqual(prof[group][name], value, places=3)
                df = campaign.read_table(os.path.join(tdir, "races.csv"))
                self.assertEqual(df.seed.tolist(), [0, 1, 2])
                self.assertTrue((df.max_time == 40).all())
                done = df[df.outcome == "completed"]
                median = done.lap_time.median() if len(done) else tune.NO_LAP
                self.assertAlmostEqual(t.value, 1000 * (1 - len(done) / 3) + median, places=6)
                self.assertIn(f"trial {t.number}: J {t.value:.3f}", p.stdout)

            with open(best) as f:
                prof = yaml.safe_load(f)
            for key, value in study.best_trial.params.items():
                group, name = key.split(".")
                self.assertAlmostEqual(prof[group][name], value, places=3)
            accept = subprocess.run([ct.BATCH_RACER, "--seeds", "0", "--profile", best, "--max-time", "1",
                                     "--jobs", "1", "--quiet"], capture_output=True, text=True, env=ct.ENV)
            self.assertIn(accept.returncode, (0, 3), f"batch_racer refuses the best profile: {accept.stderr}")

            with open(os.path.join(folder, "report.yaml")) as f:
                report = yaml.safe_load(f)
            self.assertEqual(report["best_trial"]["number"], study.best_trial.number)
            for name in ("best", "base"):
                self.assertEqual(report["holdout"][name]["races"], 2)
            held = campaign.read_table(os.path.join(folder, "holdout.csv"))
            self.assertEqual(sorted(set(held.seed)), [100000, 100001], "held-out seeds only")
            self.assertEqual(held.name.tolist(), ["best"] * 2 + ["base"] * 2)
            for png in ("optimization_history.png", "param_importances.png"):
                self.assertGreater(os.path.getsize(os.path.join(folder, png)), 5000, png)
            self.assertIn("held out (100000:100001), best:", p.stdout)

            p = ct.script("tune.py", *args, "--trials", "1")  # resume: one more trial in the same study
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("trial 3: J", p.stdout)
            study = optuna.load_study(study_name="t", storage=storage)
            self.assertEqual(len(study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))), 4)

            p = ct.script("tune.py", *[a if a != "0:2" else "0:3" for a in args], "--trials", "1")
            self.assertEqual(p.returncode, 1)
            self.assertIn("study 't'", p.stderr)
            self.assertIn("'seeds': ('0:2', '0:3')", p.stderr)


class ImportanceWithFewTrials(unittest.TestCase):
    def test_one_trial_gives_a_message_not_a_crash(self):
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = optuna.create_study()
        study.optimize(lambda t: t.suggest_float("x", 0, 1), n_trials=1)
        with tempfile.TemporaryDirectory() as tmp:
            files, notes = tune.save_plots(study, tmp)
            self.assertEqual([os.path.basename(f) for f in files], ["optimization_history.png"])
            self.assertIn("need at least 2 completed trials, the study has 1", notes[0])


if __name__ == "__main__":
    ct.main(__name__)
