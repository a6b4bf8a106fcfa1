"""Faults injected mid-game, world side: what goes wrong between two moves, and its effect on the world.

    r = reality.Reality.sample("hard", 3).with_faults(0.05)
    world = sim.World(reality=r)         # its FaultPlan: rate 0.05 a move, every class, seeded by r
    world.between_moves()                # between two moves: one fault with probability rate, or none
    world.inject("app_freeze")           # or this one, now
    with world.referee():
        world.fault_counts()             # {class: {"injected": n, "took_effect": n}}

The classes (`FAULT_CLASSES`) and what each does:
- phone_nudge: the phone moves now, nudge_min_mm..nudge_max_mm in a random direction along the table,
  turned by up to nudge_max_deg about its screen's centre (kept within nudge_leash_mm and
  nudge_leash_deg of where the game began: a nudge that would leave goes back toward the start).
- swipe_dropped: the next swipe is lost by the touchscreen: the next touch that starts on the board and
  makes a gesture never reaches the game (taps, touches too short for a gesture - the robot feeling
  the glass - and touches off the board go through).
- double_gesture: the next gesture the app receives is applied twice (the game moves twice; its log
  entry's moved_again says whether the second application moved the board: where it could not, the
  fault leaves no trace).
- frame_lost: the next `hand_image()` raises `FrameLost` (no frame; nothing else changes).
- app_freeze: the next gesture the app receives is ignored, and from then the app ignores every
  gesture and does not redraw for freeze_min_s..freeze_max_s.
- joint_stall: the next joint commanded to move is held for stall_min_s..stall_max_s (C++
  World.stall_next_motion): its servo moves it only with stall_torque of its torque limit, and only
  once its error is large enough to saturate the servo; then it lets go.
A fault is counted as injected when it is asked for and as having taken effect when its event comes
(for a nudge, at once). Some take effect without a trace anything could sense (`unobservable`): a
double gesture whose second application moved nothing (moved_again False) or left a board one
application can give (looks_once True: the second slide moved only the first one's new tile, or the
two look like one move of another direction), and a lost swipe whose
stroke the panel reported as two touches, the second with the same gesture, down within
SAME_STROKE_S of the lost one's lift and applied by the app (same_stroke True: the game moved once,
as that swipe registered once moves it). The figures are the reality's faults group; an ideal
reality (or none) takes the group's nominal figures (the same at every level), so faults can come
on top of any level.
Noticing and recovering are the robot's business; the referee reads the counts.
"""

from __future__ import annotations

import math

import numpy as np

from baxter2048 import game, placement
from baxter2048 import reality as reality_mod

FAULT_CLASSES = ("phone_nudge", "swipe_dropped", "double_gesture", "frame_lost", "app_freeze", "joint_stall")
# s: a touch that came down this soon after the previous one lifted is the same stroke (a bounce of the
# stylus, a touch the panel split); the robot's swipes are a move to the view and a picture apart (> 0.5 s).
SAME_STROKE_S = 0.1


def looks_once(before: np.ndarray, after: np.ndarray) -> bool:
    """Is `after` a board that one application of some gesture gives from `before` (its slide and
    merges, then one new 2 or 4 on an empty cell)? A double gesture whose second slide moved only the
    first one's new tile leaves such a board: no picture tells it from a single move."""
    before, after = np.asarray(before), np.asarray(after)
    for action in range(4):
        slid, _ = game.slide(before, action)
        if np.array_equal(slid, before):
            continue
        diff = slid != after
        if diff.sum() == 1:
            r, c = np.argwhere(diff)[0]
            if slid[r, c] == 0 and after[r, c] in (2, 4):
                return True
    return False


def unobservable(entry: dict) -> bool:
    """Did the fault of this log entry take effect without a trace (see the module's doc)?"""
    if entry["effect_at"] is None:
        return False
    if entry["class"] == "double_gesture":
        return not entry.get("moved_again", True) or bool(entry.get("looks_once", False))
    if entry["class"] == "swipe_dropped":
        return bool(entry.get("same_stroke", False))
    return False


class FrameLost(RuntimeError):
    """The hand camera delivered no frame (an injected frame_lost): capture again."""


def check_classes(classes) -> tuple[str, ...]:
    """`classes` (None: all) as a tuple of known fault classes; ValueError naming an unknown one."""
    if classes is None:
        return FAULT_CLASSES
    if isinstance(classes, str):
        classes = (classes,)
    out = tuple(classes)
    for c in out:
        if c not in FAULT_CLASSES:
            raise ValueError(f"unknown fault class {c!r} (the classes are {', '.join(FAULT_CLASSES)})")
    if not out:
        raise ValueError(f"no fault class given (the classes are {', '.join(FAULT_CLASSES)})")
    return out


def figures(reality) -> dict[str, float]:
    """The faults group's figures the world uses for `reality` (None or ideal: the nominal ones) and
    the reality's rate."""
    nominal = {f.name: f.nominal[0] for f in reality_mod.FIELDS if f.group == "faults"}
    if reality is None:
        return {**nominal, "rate": 0.0}
    if reality.level == "ideal":
        return {**nominal, "rate": reality.faults.rate}
    return dict(reality.faults)


class FaultPlan:
    """Which fault, if any, comes before each move: with probability `rate` one of `classes` (None: all),
    uniformly. Two draws from `rng` a move whatever the rate, so a seed gives the same plan."""

    def __init__(self, rate: float = 0.0, classes=None, rng: np.random.Generator | None = None):
        self.rate = reality_mod.check_fault_rate(rate)
        self.classes = check_classes(classes)
        self.rng = rng if rng is not None else np.random.default_rng(0)

    @classmethod
    def for_reality(cls, reality, classes=None, rate: float | None = None) -> FaultPlan:
        """The plan of a reality: its faults.rate (or `rate`), drawn from its "faults" stream."""
        if rate is None:
            rate = figures(reality)["rate"]
        rng = reality.stream("faults") if reality is not None else None
        return cls(rate, classes, rng)

    def draw(self) -> str | None:
        u, v = self.rng.random(), self.rng.random()
        if u >= self.rate:
            return None
        return self.classes[min(int(v * len(self.classes)), len(self.classes) - 1)]


class WorldFaults:
    """The faults of one world: what was injected, what is waiting for its event, what took effect.

    core: the C++ World (it loses touches and stalls joints); app: the world's app.PhoneApp (it
    freezes); reality: the world's (None: ideal); plan: the FaultPlan of between_moves (None: the
    reality's); rng: the faults' own draws (None: the reality's "fault_effects" stream)."""

    def __init__(self, core, app, reality=None, plan: FaultPlan | None = None, rng: np.random.Generator | None = None):
        self._core, self._app = core, app
        self.figures = figures(reality)
        self.plan = plan if plan is not None else FaultPlan.for_reality(reality)
        self.rng = rng if rng is not None else (reality.stream("fault_effects") if reality is not None
                                                else np.random.default_rng(1))
        self.log: list[dict] = []  # one dict a fault: class, time, its drawn figures, effect_at (_keys: ours)
        self._waiting: dict[str, list[dict]] = {c: [] for c in FAULT_CLASSES}
        self._start_centre = np.asarray(core.screen_frame.center, np.float64).copy()
        self._turned_deg = 0.0
        self._freeze: dict = {}  # the app_freeze entry of the app's last freeze
        self._doubled: dict = {}  # the double_gesture entry that took effect last
        self._received: dict[float, str | None] = {}  # time_up of each gesture the app received: on_gesture's answer

    # ---------------------------------------------------------------- injecting
    def between_moves(self) -> str | None:
        """Draws the plan's fault for this move and injects it; its class, or None."""
        c = self.plan.draw()
        if c is not None:
            self.inject(c)
        return c

    def inject(self, fault_class: str, rng: np.random.Generator | None = None) -> dict:
        """Injects one fault of `fault_class` now (its figures drawn from rng, default the world's);
        returns its log entry."""
        (fault_class,) = check_classes((fault_class,))
        rng = rng if rng is not None else self.rng
        f = self.figures
        entry: dict = {"class": fault_class, "time": float(self._core.time), "effect_at": None}
        if fault_class == "phone_nudge":
            entry.update(self._nudge(rng.uniform(f["nudge_min_mm"], f["nudge_max_mm"]), rng.uniform(0, 2 * math.pi),
                                     rng.uniform(-f["nudge_max_deg"], f["nudge_max_deg"])))
            entry["effect_at"] = entry["time"]
        elif fault_class == "swipe_dropped":
            entry["_touches_before"] = int(self._core.touch_count)
            self._core.drop_next_swipe(1)
        elif fault_class == "app_freeze":
            entry["duration_s"] = float(rng.uniform(f["freeze_min_s"], f["freeze_max_s"]))
            entry["ignored_gestures"] = 0
        elif fault_class == "joint_stall":
            entry["duration_s"] = float(rng.uniform(f["stall_min_s"], f["stall_max_s"]))
            entry["torque_fraction"] = float(f["stall_torque"])
            entry["_stalls_before"] = len(self._core.stalls) + self._core.stalls_pending
            self._core.stall_next_motion(entry["torque_fraction"], entry["duration_s"])
        self.log.append(entry)
        if entry["effect_at"] is None:
            self._waiting[fault_class].append(entry)
        return entry

    def _nudge(self, distance_mm: float, direction: float, turn_deg: float) -> dict:
        core, f = self._core, self.figures
        centre = np.asarray(core.screen_frame.center, np.float64)
        step = distance_mm * np.array([math.cos(direction), math.sin(direction)])
        away = 1000.0 * (centre[:2] - self._start_centre[:2])
        if np.linalg.norm(away + step) > f["nudge_leash_mm"]:
            step = -distance_mm * away / np.linalg.norm(away)  # straight back toward where the game began
        if abs(self._turned_deg + turn_deg) > f["nudge_leash_deg"]:
            turn_deg = -turn_deg
        self._turned_deg += turn_deg
        pose = core.body_pose("phone")
        core.set_body_pose("phone", placement.phone_pose(pose, centre, np.zeros(3), step[0], step[1], turn_deg))
        return {"dx_mm": float(step[0]), "dy_mm": float(step[1]), "yaw_deg": float(turn_deg)}

    # ---------------------------------------------------------------- the events they wait for
    @property
    def waiting(self) -> bool:
        return any(self._waiting.values())

    def _took_effect(self, fault_class: str, time: float) -> dict:
        entry = self._waiting[fault_class].pop(0)
        entry["effect_at"] = float(time)
        return entry

    def take_frame(self, time: float) -> None:
        """Before a hand-camera frame: raises FrameLost if a frame_lost is waiting."""
        if self._waiting["frame_lost"]:
            self._took_effect("frame_lost", time)
            raise FrameLost(f"the hand camera delivered no frame at t = {time:.3f} s (a lost frame): capture again")

    def on_gesture(self, time: float) -> str | None:
        """A gesture reaches the app at `time`: "ignore" (the app is frozen, or a freeze starts now),
        "twice" (a double_gesture), or None (the app applies it once)."""
        answer = self._on_gesture(time)
        self._received[float(time)] = answer
        return answer

    def _on_gesture(self, time: float) -> str | None:
        if self._app.frozen(time):
            self._freeze["ignored_gestures"] += 1
            return "ignore"
        if self._waiting["app_freeze"]:
            self._freeze = self._took_effect("app_freeze", time)
            self._freeze["ignored_gestures"] = 1
            self._app.freeze(time, time + self._freeze["duration_s"])
            return "ignore"
        if self._waiting["double_gesture"]:
            self._doubled = self._took_effect("double_gesture", time)
            return "twice"
        return None

    def applied_twice(self, moved_again: bool, looks_once: bool = False) -> None:
        """The app applied the double_gesture's gesture a second time: did the game move again, and
        does the board it left look like one application (`looks_once`)?"""
        self._doubled["moved_again"] = bool(moved_again)
        self._doubled["looks_once"] = bool(moved_again and looks_once)

    def sync(self) -> None:
        """Marks the touchscreen's dropped touches and the joints' stalls that have come since."""
        drops = self._waiting["swipe_dropped"]
        while drops and len(drops) > self._core.drops_pending:
            lost = self._core.dropped_touches()
            entry = self._took_effect("swipe_dropped", lost[-1].time_up if lost else self._core.time)
            if lost:
                entry["_lost"] = (lost[-1].time_down, lost[-1].time_up, int(lost[-1].gesture))
        for entry in self.log:
            if entry["class"] == "swipe_dropped" and "_lost" in entry and "same_stroke" not in entry:
                self._same_stroke(entry)
        stalls = self._core.stalls
        while self._waiting["joint_stall"] and len(stalls) > self._waiting["joint_stall"][0]["_stalls_before"]:
            entry = self._waiting["joint_stall"][0]
            s = stalls[entry["_stalls_before"]]
            entry["joint"] = int(s["actuator"])
            self._took_effect("joint_stall", s["start"])

    def _same_stroke(self, entry: dict) -> None:
        """A lost swipe's same_stroke, once the touch after it is in the log and its gesture was offered
        to the app: that touch came down within SAME_STROKE_S of the lost one's lift with the same
        gesture, and the app applied it (it was not frozen)."""
        down, up, gesture = entry["_lost"]
        later = [t for t in self._core.touches(entry["_touches_before"]) if t.time_down > down]
        if not later:
            return
        after = min(later, key=lambda t: t.time_down)
        if after.gesture == gesture and after.time_down - up <= SAME_STROKE_S:
            if after.time_up not in self._received:
                return  # not offered to the app yet
            entry["same_stroke"] = self._received[after.time_up] != "ignore"
        else:
            entry["same_stroke"] = False

    # ---------------------------------------------------------------- the record
    def counts(self) -> dict[str, dict[str, int]]:
        """{class: {"injected": n, "took_effect": n}} for every class."""
        self.sync()
        out = {c: {"injected": 0, "took_effect": 0} for c in FAULT_CLASSES}
        for entry in self.log:
            out[entry["class"]]["injected"] += 1
            out[entry["class"]]["took_effect"] += entry["effect_at"] is not None
        return out
