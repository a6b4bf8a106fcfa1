"""Noticing what went wrong between plan and outcome, from what the robot senses, and recovering.

The robot never learns which fault the world injected (that is the referee's truth); it notices
symptoms and logs each as a `Notice` (what it saw, the world-time window in which its cause must lie,
whether it recovered):
- "no_frame": the hand camera delivered no frame -> capture again (`Recovery.capture`);
- "board_moved": the board lies off where the phone's estimate puts it -> localize again;
- "no_change": the board did not change after a swipe -> swipe again; a second one in a row may be
  an app that froze: wait, then swipe again;
- "moved_twice": the board changed as two moves in the swipe's direction would -> go on from the
  board the camera sees;
- "joint_lag": during a move to a view, a joint's encoders missed the robot's own model's prediction
  for the same joint targets far more than the true arm's moves alike have missed it, or, for a move
  watched often before, fell behind that move's own misses knot by knot or took back its motion as
  a joint held where it was does (`Recovery.move`) -> hold until the arm is at rest (else move again).
The referee matches the notices with the faults the world injected (by class and time window) for the
report's per-class counts (`referee.fault_accounts`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from baxter2048 import faults as faults_mod
from baxter2048.robot.body import Body
from baxter2048.robot.settings import RobotFailure

SYMPTOMS = ("no_frame", "board_moved", "no_change", "moved_twice", "joint_lag")
# Which symptom each fault class shows (the referee's matching; the robot cannot tell the classes apart).
SYMPTOM_OF = {"phone_nudge": "board_moved", "swipe_dropped": "no_change", "double_gesture": "moved_twice",
              "frame_lost": "no_frame", "app_freeze": "no_change", "joint_stall": "joint_lag"}
assert set(SYMPTOM_OF) == set(faults_mod.FAULT_CLASSES)


@dataclass
class RecoverySettings:
    """How hard the robot tries before it gives up, and what it takes for a symptom."""

    max_lost_frames: int = 3        # frames lost in a row before the camera is taken for gone
    frame_retry_s: float = 0.034    # wait before capturing again (a frame at 30 Hz)
    # A second swipe in a row that the board ignored: the app may have frozen (apps hang for up to
    # about a second); wait this long before the next swipe.
    freeze_wait_s: float = 1.0
    # A joint lagging its command: after a move, its encoders differ from the robot's model's
    # prediction for the same joint targets (the nominal arm) by more than lag_model_mrad (the
    # encoders' noise, backlash) plus a fraction of the move's size (its largest joint motion; the
    # joints pull on each other): the fraction the true arm's earlier moves alike have shown for that
    # joint - moves in about the same direction (cosine at least lag_alike) that move every joint
    # about as far (all joints' motions within lag_near of the move's size: a move that turns the
    # wrist twice as far misses by more there) - their lower quartile (a stalled joint only adds to a
    # miss, so the quartile stands while faults are rarer than one move alike in four), lag_margin of
    # it more, and lag_spread times the lower quartile of their distances from it (an arm whose
    # backlash and noise make its misses vary); with no such move yet, lag_first_per_rad ...
    lag_model_mrad: float = 1.5
    lag_alike: float = 0.95
    lag_near: float = 0.15
    lag_margin: float = 0.5
    lag_spread: float = 3.0
    lag_first_per_rad: float = 0.2
    lag_min_motion_rad: float = 0.01  # moves smaller than this teach nothing
    # ... unless the same move was watched before: at least lag_same_min earlier moves to the same
    # target (each joint's rounded to lag_same_rad) from about the same start (every joint's command
    # within lag_same_rad), whose misses trace about the same path knot by knot (the model errs alike
    # on the same motion). Then a joint lags when, at some knot, it falls behind (against its motion)
    # the median of the last lag_same_max such moves' misses by more than lag_same_spread times the
    # 90th percentile of their own largest distances from that median (a move that starts at another
    # phase of the 100 Hz joint loop misses a fast joint's path by a few mrad more: one in five or
    # so), plus lag_same_floor_mrad (the encoders' noise). A move watched fewer
    # times is judged against moves alike, but a miss it did not fall behind those few by more than
    # lag_model_mrad is none.
    lag_same_rad: float = 0.003
    lag_same_min: int = 6
    lag_same_max: int = 30
    lag_same_spread: float = 2.0
    lag_same_floor_mrad: float = 0.3
    # A stalled joint is held where it was: on a move watched lag_same_min times, a joint whose motion
    # (the model's from this start plus the median of the same move's misses) stands lag_held_path
    # times out of those misses' scatter (their median distance from the median) is held when its
    # misses, less those of the same move, take back between lag_held_min and lag_held_max of that
    # motion (least squares, knot by knot; the start taken from the reading at the move's start and
    # its first lag_held_start_knots knots, before the joint loop passes the new command on), and
    # more than lag_held_spread times the 90th percentile of what the earlier such moves took back
    # (a joint turned only ~1 mrad to counter the others, under its moves' own spread, is seen), by
    # lag_held_floor_mrad more (a wrist turned a few tenths of a mrad misses by about that, now and then).
    lag_held_min: float = 0.5
    lag_held_max: float = 1.5
    lag_held_spread: float = 2.0
    lag_held_path: float = 4.0
    lag_held_start_knots: int = 2
    lag_held_floor_mrad: float = 0.1
    rest_mrad: float = 1.0          # after a lag: the arm is at rest when no joint moves more than this in a hold ...
    rest_hold_s: float = 0.1        # ... of this long
    max_rest_holds: int = 5         # holds before the move is made again
    max_lag_retries: int = 2        # moves made again before giving up


class _JointWatch:
    """The world as a watched move sees it: every knot it follows is stepped alone (the same physics)
    and recorded with the encoders' reading after it; the rest is the world's."""

    def __init__(self, world):
        self.world = world
        self.command: list[np.ndarray] = []
        self.measured: list[np.ndarray] = []

    def follow(self, ctrl_trajectory, substeps: int = 6) -> None:
        traj = np.asarray(ctrl_trajectory, dtype=np.float64)
        # What it returns is the touch log: the world's, unread.
        self.world.follow(traj, substeps, encoders=self.measured)
        self.command.extend(u[:7].copy() for u in traj)

    def __getattr__(self, name):
        return getattr(self.world, name)


@dataclass
class Notice:
    """One symptom the robot noticed: `symptom` (SYMPTOMS), during move `move` (1-based), its cause
    within world times [t0, t1], what it saw, and whether it recovered."""

    symptom: str
    move: int
    t0: float
    t1: float
    detail: str = ""
    recovered: bool = False

    def to_json(self) -> dict:
        return asdict(self)


class Recovery:
    """The symptoms of one game (`notices`: the robot's own log) and the recoveries that need the body.

    body: the robot's Body; settings: RecoverySettings; move_number: () -> the current move (1-based)."""

    def __init__(self, body: Body, settings: RecoverySettings | None = None, notices: list | None = None,
                 move_number=lambda: 0):
        self.body = body
        self.settings = settings or RecoverySettings()
        self.notices: list[Notice] = notices if notices is not None else []
        self._move_number = move_number
        self.last_lag: tuple[np.ndarray, np.ndarray] | None = None  # (command, error) of the last watched move
        # (direction, each joint's motion, each joint's miss / the move's size) of the watched moves
        self._lag_moves: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._lag_arrays: list[np.ndarray] | None = None  # _lag_table's copy of _lag_moves, its first
        self._lag_rows = 0                                 # _lag_rows rows filled
        # Per target (each joint's rounded to lag_same_rad): the start commands and the misses at each
        # knot (knot x joint) of the watched moves to it, and (_lag_motions) the model's motion of each
        # from its start (knot x joint).
        self._lag_traces: dict[tuple, tuple[list, list]] = {}
        self._lag_motions: dict[tuple, list] = {}

    def notice(self, symptom: str, t0: float, t1: float | None = None, detail: str = "",
               recovered: bool = False) -> Notice:
        if symptom not in SYMPTOMS:
            raise ValueError(f"unknown symptom {symptom!r} (the symptoms are {', '.join(SYMPTOMS)})")
        n = Notice(symptom, int(self._move_number()), float(t0), float(self.body.world.time if t1 is None else t1),
                   detail, recovered)
        self.notices.append(n)
        return n

    def where(self) -> str:
        return f"move {self._move_number()} (t = {self.body.world.time:.3f} s)"

    # ------------------------------------------------------------------ no frame
    def capture(self) -> np.ndarray:
        """The hand camera's picture; a lost frame is noticed and captured again, at most
        max_lost_frames in a row (then RobotFailure naming the lost frames and where)."""
        s = self.settings
        lost: list[Notice] = []
        while True:
            t = self.body.world.time
            try:
                rgb = self.body.capture()
            except faults_mod.FrameLost as exc:
                lost.append(self.notice("no_frame", t, t, str(exc)))
                if len(lost) > s.max_lost_frames:
                    raise RobotFailure(f"{self.where()}: the hand camera delivered no frame {len(lost)} times in "
                                       f"a row (frame_lost)") from exc
                self.body.hold(s.frame_retry_s)
                continue
            for n in lost:
                n.recovered = True
            return rgb

    # ------------------------------------------------------------------ a joint that lags
    def move(self, q_target: np.ndarray) -> None:
        """Body.move_to(q_target) with the encoders watched at every knot (the same joint targets, so
        the same motion): a joint that lagged is noticed and the arm held until it is at rest (a
        stalled joint lets go and its servo brings it to its target), or the move made again, at most
        max_lag_retries times (then RobotFailure naming the joint and where)."""
        s = self.settings
        q_target = np.asarray(q_target, dtype=np.float64)
        lagged: list[Notice] = []
        for _ in range(s.max_lag_retries + 1):
            t0 = self.body.world.time
            lag = self._watched_move(q_target)
            if lag is None:
                for n in lagged:
                    n.recovered = True
                return
            joint, mrad = lag
            n = self.notice("joint_lag", t0, detail=f"joint {self.body.world.joint_names[joint]} missed the model's "
                                                    f"prediction by {mrad:.1f} mrad beyond its moves alike")
            lagged.append(n)
            if self._rest():
                n.recovered = True
                return
        raise RobotFailure(f"{self.where()}: joint {self.body.world.joint_names[joint]} keeps lagging its command "
                           f"after {s.max_lag_retries + 1} moves (a stalled joint)")

    def _watched_move(self, q_target: np.ndarray) -> tuple[int, float] | None:
        """Body.move_to(q_target) with the encoders read after every knot; (joint, excess mrad) of the
        worst joint when one lagged, else None."""
        body = self.body
        start = np.asarray(body.world.ctrl, dtype=np.float64)[:7]
        q0, qdot0 = body.joints()
        watch = _JointWatch(body.world)
        body.world = watch
        try:
            body.move_to(q_target)
        finally:
            body.world = watch.world
        if not watch.command:
            return None
        command = np.array(watch.command)
        # From rest: a move to the view starts where a swipe's lift or a hold ended still, and the
        # encoders' velocity (two readings a command period apart) is mostly their noise there.
        predicted = self._predict(q0, np.zeros_like(qdot0), start, command)
        error = np.array(watch.measured) - predicted
        motion = float(np.abs(command - start).max())  # the move's size
        direction = (q_target - start) / max(float(np.linalg.norm(q_target - start)), 1e-12)
        self.last_lag = (command, error)
        s = self.settings
        joint_motion = np.abs(command - start).max(axis=0)
        excess = self._lag_beyond_same(start, q_target, error)
        if excess is None:
            fraction = self._lag_fraction(direction, joint_motion, motion)
            excess = 1e3 * (np.abs(error).max(axis=0) - fraction * motion) - s.lag_model_mrad
            same = self._behind_same(start, q_target, error)
            if same is not None:  # a miss the same move has shown before, within lag_model_mrad, is none
                excess = np.minimum(excess, same[0] - s.lag_model_mrad)
        else:
            excess = np.maximum(excess, self._held_same(start, q_target, error, predicted - q0))
        if motion >= s.lag_min_motion_rad:  # every move (a rare lag leaves the lower quartile as it was)
            self._lag_moves.append((direction, joint_motion, np.abs(error).max(axis=0) / motion))
        starts, errors = self._lag_traces.setdefault(self._target_key(q_target), ([], []))
        starts.append(start)
        errors.append(error)
        motions = self._lag_motions.setdefault(self._target_key(q_target), [])
        motions.extend([None] * (len(errors) - 1 - len(motions)))
        motions.append(predicted - q0)
        joint = int(np.argmax(excess))
        return (joint, float(excess[joint])) if excess[joint] > 0 else None

    def _behind_same(self, start: np.ndarray, q_target: np.ndarray, error: np.ndarray):
        """(mrad per joint: how far the move's misses, `error` (knot x joint), fell behind against the
        joint's motion those of the same move watched before, at most - their median at each knot;
        mrad per joint: the 90th percentile of those moves' own largest distances from that median; how
        many), or None when that move was not watched before."""
        s = self.settings
        starts, errors = self._lag_traces.get(self._target_key(q_target), ([], []))
        if not starts:
            return None
        near = np.flatnonzero(np.abs(np.array(starts) - start).max(axis=1) <= s.lag_same_rad)
        if not len(near):
            return None
        same = [errors[i] for i in near[-s.lag_same_max:]]
        knots = min(len(error), *(len(e) for e in same))
        traces = np.array([e[:knots] for e in same])
        median = np.median(traces, axis=0)
        behind = -(error[:knots] - median) * np.sign(q_target - start)
        spread = np.percentile(np.abs(traces - median).max(axis=1), 90, axis=0)
        return 1e3 * behind.max(axis=0), 1e3 * spread, len(same)

    def _held_same(self, start: np.ndarray, q_target: np.ndarray, error: np.ndarray,
                   motion: np.ndarray) -> np.ndarray:
        """Per joint, mrad: how much of its motion (`motion`: the model's from this start, knot x joint,
        plus the median of the same move's misses) the move's misses (`error`) took back beyond the
        bar of a held joint (RecoverySettings.lag_held_*); -inf where no bar holds (the move not
        watched lag_same_min times with its motions, or a joint the test does not apply to)."""
        s = self.settings
        out = np.full(7, -np.inf)
        key = self._target_key(q_target)
        starts, errors = self._lag_traces.get(key, ([], []))
        motions = self._lag_motions.get(key, [])
        near = [i for i in np.flatnonzero(np.abs(np.array(starts) - start).max(axis=1) <= s.lag_same_rad)
                if i < len(motions) and motions[i] is not None] if starts else []
        near = near[-s.lag_same_max:]
        if len(near) < s.lag_same_min:
            return out
        knots = min(len(error), *(len(errors[i]) for i in near))
        traces = np.array([errors[i][:knots] for i in near])
        median = np.median(traces, axis=0)
        n0 = s.lag_held_start_knots

        def taken_back(miss, path):  # the share of `path` that `miss` took back, per joint
            miss = miss - miss[:n0].sum(axis=0) / (n0 + 1)  # the start: its reading (a miss of 0) and n0 knots
            return -(miss * path).sum(axis=0) / np.maximum((path * path).sum(axis=0), 1e-18)

        path = motion[:knots] + median
        held = taken_back(error[:knots] - median, path)
        before = np.array([taken_back(traces[k] - median, motions[i][:knots] + median) for k, i in enumerate(near)])
        bar = np.maximum(s.lag_held_min, s.lag_held_spread * np.percentile(np.abs(before), 90, axis=0))
        size = np.abs(path).max(axis=0)
        scatter = np.median(np.abs(traces - median), axis=(0, 1))
        applies = (size > s.lag_held_path * scatter) & (held <= s.lag_held_max)
        out[applies] = (1e3 * (held - bar) * size - s.lag_held_floor_mrad)[applies]
        return out

    def _target_key(self, q_target: np.ndarray) -> tuple:
        """A watched move's target, each joint's rounded to lag_same_rad."""
        return tuple(np.round(q_target / self.settings.lag_same_rad).astype(int).tolist())

    def _lag_beyond_same(self, start: np.ndarray, q_target: np.ndarray, error: np.ndarray) -> np.ndarray | None:
        """Per joint, mrad: how far the move's misses (`error`, knot x joint) fell behind, against each
        joint's motion, those of the same move watched before beyond what they vary among themselves;
        None when that move was not watched lag_same_min times yet."""
        s = self.settings
        same = self._behind_same(start, q_target, error)
        if same is None or same[2] < s.lag_same_min:
            return None
        behind, spread, _ = same
        return behind - s.lag_same_spread * spread - s.lag_same_floor_mrad

    def _lag_fraction(self, direction: np.ndarray, joint_motion: np.ndarray, motion: float) -> np.ndarray:
        """Per joint, the fraction of a move's size (`motion`) by which the arm may miss the model's
        prediction in a move along `direction` (unit, joint space) that moves each joint `joint_motion`
        (rad)."""
        s = self.settings
        near = s.lag_near * motion
        d, moved, ratio = self._lag_table()
        alike = (d @ direction >= s.lag_alike) & (np.sqrt(((moved - joint_motion) ** 2).sum(axis=1)) <= near)
        if not alike.any():
            return np.full(7, s.lag_first_per_rad)
        ratios = ratio[alike]
        low = np.percentile(ratios, 25, axis=0)
        return (1.0 + s.lag_margin) * low + s.lag_spread * np.percentile(np.abs(ratios - low), 25, axis=0)

    def _lag_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The watched moves (_lag_moves) as three n x 7 arrays: directions, joint motions, ratios (rows
        appended as moves come, in arrays that grow by doubling: a look at all of them is one product)."""
        n, rows = len(self._lag_moves), self._lag_rows
        if rows < n:
            if self._lag_arrays is None or len(self._lag_arrays[0]) < n:
                grown = [np.empty((max(64, 2 * n), 7)) for _ in range(3)]
                if self._lag_arrays is not None:
                    for g, a in zip(grown, self._lag_arrays):
                        g[:rows] = a[:rows]
                self._lag_arrays = grown
            for i in range(rows, n):
                for a, v in zip(self._lag_arrays, self._lag_moves[i]):
                    a[i] = v
            self._lag_rows = n
        if self._lag_arrays is None:
            return tuple(np.empty((0, 7)) for _ in range(3))
        return tuple(a[:n] for a in self._lag_arrays)

    def _predict(self, q0: np.ndarray, qdot0: np.ndarray, ctrl0: np.ndarray, command: np.ndarray) -> np.ndarray:
        """The arm's joints after each knot of `command` from (q0, qdot0, ctrl0) as the robot's model
        has it (its nominal world, put back as it was)."""
        world = self.body.model.world
        saved = world.get_state()
        state = {k: np.array(v, dtype=np.float64, copy=True) if k != "time" else v for k, v in saved.items()}
        state["qpos"][:7], state["qvel"][:7], state["ctrl"][:7] = q0, qdot0, ctrl0
        world.set_state(state)
        core = world.core
        out = np.empty_like(command)
        try:
            for k, u in enumerate(command):
                core.set_ctrl(u)
                core.step(6)
                out[k] = np.asarray(core.get_state()[1], dtype=np.float64)[:7]
        finally:
            world.set_state(saved)
        return out

    def _rest(self) -> bool:
        """Holds until no joint moves more than rest_mrad in a hold; True if it came to rest."""
        s = self.settings
        q = self.body.joints()[0]
        for _ in range(s.max_rest_holds):
            self.body.hold(s.rest_hold_s)
            q_next = self.body.joints()[0]
            if 1e3 * np.abs(q_next - q).max() <= s.rest_mrad:
                return True
            q = q_next
        return False
