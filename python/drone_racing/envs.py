"""DroneRacing-v0: the simulator as a Gymnasium environment, one drone (DroneRacingEnv) or N drones stepped in one
C++ call (DroneRacingVectorEnv, Gymnasium's vector API). Importing this module registers the id:

    import gymnasium, drone_racing.envs
    env = gymnasium.make("DroneRacing-v0")
    envs = gymnasium.make_vec("DroneRacing-v0", num_envs=64, vectorization_mode="vector_entry_point")

One step is one control period of the race (4 physics steps, 1/240 s). Spaces, reward and options: docs/python.md.
"""
import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import core, courses

ENV_ID = "DroneRacing-v0"
SEED_RANGE = 2**31  # course seeds drawn by a reset without a seed


def make_core(num_envs=1, course=None, gates_ahead=2, gates="true", pixels=False, state="truth",
              collision_penalty=10.0, rate_penalty=0.0, max_time=None, bound_scale=1.0, camera=None,
              keep_frames=False, autoreset=True, data_dir="", config_dir=""):
    """The C++ environments (core.Envs) for the options of DroneRacingEnv."""
    if gates not in ("true", "nominal"):
        raise ValueError(f"gates must be 'true' or 'nominal', got {gates!r}")
    if state not in ("truth", "ekf"):
        raise ValueError(f"state must be 'truth' or 'ekf', got {state!r}")
    if isinstance(course, core.Course):
        course = course.copy()
    elif isinstance(course, tuple):  # (family, seed) of the track generator
        course = courses.generate(*course)
    else:
        course = courses.load(course, data_dir)
    if max_time is None:
        max_time = course.timeout + 1.0  # a drone that never arms ends too (the referee's clock starts at arming)
    return core.Envs(course, num_envs=num_envs, gates_ahead=gates_ahead, nominal_gates=gates == "nominal",
                     pixels=pixels, ekf_state=state == "ekf", collision_penalty=collision_penalty,
                     rate_penalty=rate_penalty, autoreset=autoreset, camera=bool(camera or keep_frames),
                     keep_steps=keep_frames, max_time=max_time, bound_scale=bound_scale, config_dir=config_dir)


def _spaces(envs):
    high = np.full(envs.obs_size, 1e4, np.float32)  # m, m/s, rad/s: beyond what a drone reaches before its timeout
    high[6:15] = 1.0  # the rotation matrix
    low = -high
    low[18 + 12 * envs.gates_ahead:] = 0.0  # pixels / image size and seen flags
    high[18 + 12 * envs.gates_ahead:] = 1.0
    obs = spaces.Box(low, high, dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, (4,), np.float64)  # float64: a racer's command maps to an action and back exactly
    return obs, act


def _course_seed(rng, seed, options):
    """(course seed, noise seed) of a reset: options' course_seed / noise_seed / nominal, else the reset's seed,
    else a draw from the environment's generator; the noise seed is 1 + the course seed (batch_racer's)."""
    options = options or {}
    unknown = set(options) - {"course_seed", "noise_seed", "nominal"}
    if unknown:
        raise ValueError(f"unknown reset options {sorted(unknown)} (course_seed, noise_seed, nominal)")
    if options.get("nominal"):
        cs = -1
    elif "course_seed" in options:
        cs = int(options["course_seed"])
        if cs < 0:
            raise ValueError("course_seed must be >= 0")
    elif seed is not None:
        cs = int(seed)
    else:
        cs = int(rng.integers(SEED_RANGE))
    return cs, int(options.get("noise_seed", max(cs, 0) + 1))


class DroneRacingEnv(gymnasium.Env):
    """One drone racing a course. Observation (float32): position (3, world), velocity (3, body), attitude
    (9, body->world rotation, row-major), body rates (3), then each of the next `gates_ahead` race gates' 4
    corners relative to the drone in the body frame (12 each); with pixels=True also each of those gates' 4
    markers in the last beacon frame (u / width, v / height, seen: 12 each). state='ekf': the state part from
    the EKF (IMU + pose sensor) instead of the truth. Action (float64, [-1, 1]): body rates / max_body_rate,
    thrust as (a + 1) / 2 of the rotors' maximum. Reward: progress along the course (start -> gate centres in
    race order) minus rate_penalty |body rates| minus collision_penalty on a collision. Terminated: collision
    or finish; truncated: the course's timeout or max_time. keep_frames=True puts each period's core.Frame in
    info['frame'] (what core.Racer acts on)."""

    metadata = {"render_modes": []}

    def __init__(self, **options):
        options.pop("render_mode", None)
        self._keep_frames = bool(options.get("keep_frames", False))
        self._core = make_core(num_envs=1, autoreset=False, **options)
        self.observation_space, self.action_space = _spaces(self._core)
        self._obs = np.zeros((1, self._core.obs_size), np.float32)
        self._reward = np.zeros(1)
        self._terminated = np.zeros(1, bool)
        self._truncated = np.zeros(1, bool)
        self._started = False

    @property
    def course(self):
        """The course of the current run (its true gates)."""
        return self._core.simulator(0).course

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        cs, ns = _course_seed(self.np_random, seed, options)
        self._core.reset(0, cs, ns, self._obs[0])
        self._started = True
        return self._obs[0].copy(), self._core.info(0, self._keep_frames)

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        self._core.step(action, self._obs, self._reward, self._terminated, self._truncated)
        return (self._obs[0].copy(), float(self._reward[0]), bool(self._terminated[0]), bool(self._truncated[0]),
                self._core.info(0, self._keep_frames))

    def action_for(self, rates, thrust):
        """The action giving this command (body rates rad/s, thrust N): exactly, when one does."""
        return self._core.action(rates, thrust)

    def command_for(self, action):
        """The command (body rates rad/s, thrust N) this action gives."""
        return self._core.command(action)


class DroneRacingVectorEnv(VectorEnv):
    """N drones (DroneRacingEnv's options) stepped in one C++ call. A drone that ended is reset at its next step
    (Gymnasium's next-step autoreset: that step's action is ignored, its reward is 0). reset(seed=s) gives drone i
    the course seed s + i; later resets draw from each drone's own generator."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs=1, **options):
        options.pop("render_mode", None)
        if options.pop("keep_frames", False):
            raise ValueError("keep_frames is for the single environment")
        self._core = make_core(num_envs=num_envs, autoreset=True, **options)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._obs = np.zeros((num_envs, self._core.obs_size), np.float32)
        self._reward = np.zeros(num_envs)
        self._terminated = np.zeros(num_envs, bool)
        self._truncated = np.zeros(num_envs, bool)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise ValueError(f"{len(seed)} seeds for {self.num_envs} environments")
            seeds = list(seed)
        else:
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        for i, s in enumerate(seeds):
            cs, ns = _course_seed(self.np_random, s, options)
            self._core.reset(i, cs, ns, self._obs[i])
        return self._obs.copy(), {}

    def step(self, actions):
        self._core.step(actions, self._obs, self._reward, self._terminated, self._truncated)
        return self._obs.copy(), self._reward.copy(), self._terminated.copy(), self._truncated.copy(), {}


class RacerPolicy:
    """The built-in racer (core.Racer) driving a DroneRacingEnv made with keep_frames=True:
    action = policy(obs, info). A new racer starts at each run's first frame."""

    def __init__(self, env, **racer_options):
        self.env = env.unwrapped
        self.options = racer_options
        self.racer = None

    def __call__(self, obs, info):
        if "frame" not in info:
            raise ValueError("RacerPolicy needs info['frame']: make the environment with keep_frames=True")
        frame = info["frame"]
        if frame.initial:
            self.racer = core.Racer(self.env.course, noise_seed=info["noise_seed"], **self.options)
        return self.env.action_for(*self.racer.act(frame))


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="drone_racing.envs:DroneRacingEnv",
                       vector_entry_point="drone_racing.envs:DroneRacingVectorEnv")
