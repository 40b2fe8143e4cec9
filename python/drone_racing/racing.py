"""The built-in racer in Python: race() flies one race as batch_racer does (core.Simulator + core.Racer, one
control period per step) and returns the fields of its CSV line."""
from . import core, courses


def race(seed=0, course=None, gates=None, noise_seed=None, max_time=0.0, controller="geometric",
         estimator="pose_differencing", profile="", perception="", pixel_noise=-1.0, dropout=-1.0, mislabel=-1.0,
         bound_scale=1.0, data_dir="", config_dir=""):
    """One race on `course` (a core.Course, a course file, or None: the AlphaPilot final course) with the true gates
    of draw `seed` or of the FlightGoggles file `gates`, noise seed 1 + seed unless given (batch_racer's).
    Returns a dict: outcome, gates_passed, gates_total, all_gates, lap_time (NaN unless completed), score,
    max_speed, mean_speed, collision_with, end_time, gate_times, max_gate_error, failure fields, seed, noise_seed."""
    if not isinstance(course, core.Course):
        course = courses.load(course, data_dir)
    sim = core.Simulator(course, camera=True, pixel_noise=pixel_noise, dropout=dropout, mislabel=mislabel,
                         max_time=max_time, config_dir=config_dir)
    frame = sim.reset(seed=None if gates else seed, gates=gates, noise_seed=noise_seed, bound_scale=bound_scale)
    racer = core.Racer(sim.course, controller=controller, estimator=estimator, profile=profile, perception=perception,
                       noise_seed=sim.noise_seed, config_dir=config_dir)
    while not frame.finished:
        frame = sim.step(*racer.act(frame))
    racer.observe(frame)  # the last step's sensors, as the batch racer delivers them before it stops
    report = core.race_report(sim, racer)
    report.update(seed=None if gates else seed, gates=gates, noise_seed=sim.noise_seed, controller=controller,
                  estimator=estimator)
    return report
