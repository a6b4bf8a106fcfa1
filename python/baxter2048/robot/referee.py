"""The referee: the one place of the robot's code that reads the world's ground truth - the game's
board, score, max tile and end, the touch log, the phone's true pose and the drawn reality. It reads
them through `world.referee()` (the world's ground-truth accessors raise on the robot's side) and
only writes the report's columns of truth (MoveRecord.true_board and .registered, misreads_applied,
unsafe_touches, max_tile, score, sim_s, game_over_inferred_correctly, reality, faults); nothing it
reads flows back into the loop's decisions. It also has the world draw its faults between two moves
(`between_moves`: the robot is not told what came) and accounts for them at the end (`fault_accounts`:
the world's fault log against the robot's notices). It films the game, when asked: a video watches
from the world's side.
"""

from __future__ import annotations

import numpy as np

from baxter2048.faults import FAULT_CLASSES, unobservable
from baxter2048.reality import Reality
from baxter2048.robot.recovery import SYMPTOM_OF, SYMPTOMS
from baxter2048.robot.report import GameReport, MoveRecord

_EPS_S = 1e-6  # world times compared across the log and the notices


def phone_errors(estimate, truth, nominal) -> dict:
    """How an estimated glass (ScreenFrame) lies against the true one, and the true one against the
    nominal spot: mm and degrees (position: in the true glass' plane; height: along its normal)."""
    n = np.asarray(truth.normal, dtype=np.float64)
    c_true = np.asarray(truth.center, dtype=np.float64)
    d = np.asarray(estimate.center, dtype=np.float64) - c_true
    height = float(d @ n)
    off = c_true - np.asarray(nominal.center, dtype=np.float64)
    right = np.asarray(estimate.right, dtype=np.float64)
    yaw = np.degrees(np.arctan2(right @ np.asarray(truth.up), right @ np.asarray(truth.right)))
    tilt = np.degrees(np.arccos(np.clip(np.asarray(estimate.normal) @ n, -1.0, 1.0)))
    return {"true_offset_mm": 1e3 * float(np.linalg.norm(off - (off @ n) * n)),
            "position_error_mm": 1e3 * float(np.linalg.norm(d - height * n)),
            "yaw_error_deg": abs(float(yaw)), "height_error_mm": 1e3 * abs(height),
            "tilt_error_deg": float(tilt)}


def fault_accounts(fault_log: list[dict], notices: list) -> dict:
    """Per fault class {"injected", "detected", "recovered", "unobservable"}, and "unmatched" (notices by
    symptom that no injected fault explains). An injected fault is detected when a notice of its
    symptom (recovery.SYMPTOM_OF) has its effect's time in its window (each notice explains one
    fault), recovered when that notice says so; unobservable when it took effect without a trace
    (faults.unobservable: a double gesture whose second application moved nothing or left a board one
    move gives, a lost swipe whose
    stroke's next touch made the same gesture and reached the game). A fault still waiting for its event at
    the end is injected only."""
    out = {c: {"injected": 0, "detected": 0, "recovered": 0, "unobservable": 0} for c in FAULT_CLASSES}
    used = [False] * len(notices)
    for entry in sorted(fault_log, key=lambda e: e["time"]):
        acc = out[entry["class"]]
        acc["injected"] += 1
        t = entry["effect_at"]
        if t is None:
            continue
        if unobservable(entry):
            acc["unobservable"] += 1
            continue
        for i, n in enumerate(notices):
            if not used[i] and n.symptom == SYMPTOM_OF[entry["class"]] and n.t0 - _EPS_S <= t <= n.t1 + _EPS_S:
                used[i] = True
                acc["detected"] += 1
                acc["recovered"] += bool(n.recovered)
                break
    out["unmatched"] = {s: sum(1 for u, n in zip(used, notices) if not u and n.symptom == s) for s in SYMPTOMS}
    return out


class Referee:
    def __init__(self, game, world, report: GameReport, video=None):
        self.game = game
        self.world = world
        self.report = report
        self.video = video
        self._true_board: np.ndarray | None = None
        self._sim_start = 0.0
        self._touches_seen = 0  # touch log entries already counted

    def truth(self):
        """A context in which the world's ground truth may be read (for the report only)."""
        return self.world.referee()

    def start(self) -> None:
        """The game starts now (the simulated time counts from here); the drawn reality is recorded."""
        with self.truth():
            self._sim_start = self.world.time
            self._touches_seen = len(self.world.touches())
            reality = self.world.reality or Reality.ideal()
            self.report.reality = reality.to_json()

    def localized(self, screen_estimate, nominal_screen) -> None:
        """The robot has placed the phone at `screen_estimate` (its ScreenFrame): how far from the truth.
        The first localization's errors are the record's `reality.phone` figures; later ones are listed
        under `reality.phone.relocalized`."""
        with self.truth():
            errors = phone_errors(screen_estimate, self.world.screen_frame, nominal_screen)
        phone = self.report.reality.setdefault("phone", {})
        if "position_error_mm" not in phone:
            phone.update(errors)
        else:
            phone.setdefault("relocalized", []).append(errors)

    def begin_move(self, read_board: np.ndarray) -> None:
        """Before the robot acts on `read_board`: note the true board, and count a misread it acts on."""
        with self.truth():
            self._true_board = self.game.board.copy()
        if not np.array_equal(self._true_board, read_board):
            self.report.misreads_applied += 1

    def end_move(self, read_board: np.ndarray, action: int, result, solve_s: float, captures: int,
                 swipes: int) -> None:
        """The move's record: what the robot read and did beside the truth and what the screen registered."""
        self.report.moves.append(MoveRecord(true_board=self._true_board.tolist(), read_board=read_board.tolist(),
                                            action=action, registered=result.gesture,
                                            peak_force_n=float(result.peak_force_n), solve_s=float(solve_s),
                                            captures=captures, swipes=swipes))

    # ------------------------------------------------------------------ what the body's actions did
    def _count_touches(self) -> None:
        """The touch log's new entries: count the unsafe ones."""
        with self.truth():
            new = self.world.touches(self._touches_seen)
        self._touches_seen += len(new)
        self.report.unsafe_touches += sum(1 for t in new if t.unsafe)

    def arm_moved(self) -> None:
        """The arm moved (to a view, a touch probe): count its unsafe touches."""
        self._count_touches()

    def captured(self, rgb) -> None:
        if self.video is not None:
            with self.truth():
                self.video.add(self.world, rgb)

    def before_swipe(self) -> None:
        if self.video is not None:
            with self.truth():
                self.video.before_swipe(self.world)

    def swiped(self, result) -> None:
        """A swipe was executed (its control.SwipeResult): count its unsafe touches."""
        self._count_touches()
        if self.video is not None:
            with self.truth():
                self.video.add_swipe(self.world, result)

    # ------------------------------------------------------------------ faults
    def between_moves(self) -> None:
        """Between two moves: the world draws its fault for the next one, if any, and injects it (not
        once the true game is over: nothing would follow). The robot is not told."""
        with self.truth():
            if self.game.over:
                return
            self.world.between_moves()

    # ------------------------------------------------------------------ the end
    def inferred_game_over(self) -> None:
        """The robot concluded the game is over without seeing it: was it?"""
        with self.truth():
            self.report.game_over_inferred_correctly = bool(self.game.over)

    def finish(self) -> None:
        """The game's true score and max tile, and the simulated time it took."""
        with self.truth():
            self.report.max_tile = self.game.max_tile
            self.report.score = self.game.score
            self.report.sim_s = self.world.time - self._sim_start
            self.report.faults = fault_accounts(self.world.fault_log, self.report.fault_notices)
