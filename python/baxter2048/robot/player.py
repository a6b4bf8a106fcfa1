"""The robot plays one game: hand camera -> board reading -> policy -> iLQR swipe -> touchscreen -> game.

Before the first move the robot finds the phone (`Localizer`: the camera and the arm's own feel; the
swipes are planned on the robot's own model with the phone where it was found). One move of
`RobotPlayer`:
  1. move the arm to the viewing pose (over the phone as the robot believes it lies: a smooth joint
     trajectory through the world's servos) and let it settle; the app is given its settle time
     after the swipe's lift (the slide and the new tile's pop);
  2. render the hand camera and read the board (the camera's exposure set by metering the board's
     gaps when the board comes out too bright: robot/exposure.py). Not found (a banner over the screen, the board in
     motion): wait in place and look again, for as long as a banner lasts. Found but a tile below
     the confidence threshold: re-capture from another pose (round the board's centre away from
     the cells not read, further each time: a glare patch moves with the camera; else a few cm and a
     little tilt, by IK), at most `max_captures` times, then fail clearly;
  3. verify: the reading must be a legal successor of the previous reading under the previous action
     (the slid board plus one new 2 or 4). A reading equal to the previous one means the swipe was
     missed: swipe again. Anything else is looked at again, first in place (two readings that differ
     are a board in motion), then from another pose;
  4. a usable reading whose board corners lie off where the estimate puts them means the phone
     moved: it is localized again, the swipes planned anew;
  5. the policy picks a legal action on the *read* board;
  6. the iLQR swipe for that direction (planned once per direction from the viewing pose on the
     robot's model, then warm-started from the arm's measured state) is executed in the world with
     its feedback gains; the touchscreen turns the contacts into a gesture, which alone steps the
     game and redraws the phone.

Between two moves (as a move's first swipe lifts off) the world may inject a fault (the referee has
it draw one: `Referee.between_moves`; the robot is not told). The robot notices each from what it
senses and recovers (robot/recovery.py): a lost frame is captured again, a board that moved in the
image is localized again, a swipe the board ignored is swiped again (after a wait when it happens
twice in a row: the app may have frozen), a board that moved twice is taken as the camera sees it,
and a joint that lagged its command (the encoders, watched through every move to a view) is waited
for. Each symptom goes into the report's `fault_notices`; a game that cannot go on fails naming the
symptom and the move.

The loop runs inside `world.robot_side()`: the world's ground truth (the game, the phone's pose, the
touch log, the drawn reality) raises there. The truth is read by the `Referee` alone, for the report.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import cv2
import numpy as np

from baxter2048 import game as game_mod
from baxter2048 import sim
from baxter2048.robot import reading as rules
from baxter2048.robot.body import Body
from baxter2048.robot.exposure import ExposureControl
from baxter2048.robot.glare import away_from_glare, away_from_unread
from baxter2048.robot.localize import GLARE_ORBIT_MAX_RAD, GLARE_ORBIT_STEP_RAD, Localizer
from baxter2048.robot.model import RobotModel
from baxter2048.robot.reading import fuse, is_successor, legal_successors, repeated_successor, terminal_successors
from baxter2048.robot.recovery import Recovery, RecoverySettings
from baxter2048.robot.referee import Referee
from baxter2048.robot.report import GameReport
from baxter2048.robot.settings import RobotFailure, RobotSettings
from baxter2048.stats import FirstReach
from baxter2048.vision import BoardReader, BoardReading, default_reader


def can_end(board: np.ndarray, action: int, repeats: int = 2) -> bool:
    """Can `action` on `board` leave a board with no legal move, its gesture applied once or up to
    `repeats` times (a gesture the app applied twice, a stroke the panel reported as two touches),
    each slide followed by a new 2 or 4?"""
    level = [np.asarray(board)]
    for _ in range(repeats):
        after_all = []
        for b in level:
            if terminal_successors(b, action)[0] > 0:
                return True
            after, moved = legal_successors(b, action)
            if moved:
                for r, c in np.argwhere(after == 0):
                    for v in (2, 4):
                        spawned = after.copy()
                        spawned[r, c] = v
                        after_all.append(spawned)
        level = after_all
    return False


class _Relocalize(Exception):
    """The board moved in the image: localize again and read again."""


# ---------------------------------------------------------------------- the player
# The directions a re-capture goes round the board in, in turn: the one asked for, then 45 and 90
# degrees beside it (the wrist cannot turn every way over a phone at the edge of its reach).
ORBIT_TURNS_RAD = (0.0, np.pi / 4, -np.pi / 4, np.pi / 2, -np.pi / 2)


class RobotPlayer:
    """One robot, one phone, one game. `agent` has reset() and act(board) -> action. `reality`: the
    world's differences from the robot's beliefs (baxter2048.reality.Reality; None: the ideal world)
    -- given to the world, never to the robot; `faults`: the world's sim.FaultPlan (None: the
    reality's, its faults.rate a move); `recovery`: RecoverySettings."""

    def __init__(self, agent, seed: int = 0, agent_name: str = "agent", settings: RobotSettings | None = None,
                 reader: BoardReader | None = None, video=None, plans: dict | None = None, reality=None,
                 faults: sim.FaultPlan | None = None, recovery: RecoverySettings | None = None):
        self.settings = settings or RobotSettings()
        self.agent = agent
        self.agent_name = agent_name
        self.seed = seed
        self.report = GameReport(seed=seed, agent=agent_name)
        # The world: the phone's game inside the simulator. Only the referee holds the game.
        game = game_mod.Game(seed)
        world = sim.World(game=game, reality=reality, faults=faults)
        self.referee = Referee(game, world, self.report, video)
        self.reader = reader or default_reader()
        # The robot: its own model of the world (the nominal scene), its body, its way of finding the phone.
        self.model = RobotModel(scene=world.scene, layout=world.layout)
        self.body = Body(world, self.model, self.settings, rng=np.random.default_rng(seed ^ 0x0B0), plans=plans,
                         timings=self.report.time_split_s, witness=self.referee)
        self.localizer = Localizer(self.body, self.model, self.settings.localize)
        self.exposure = ExposureControl(world, self.settings.exposure, world.layout)
        self.recovery = Recovery(self.body, recovery, self.report.fault_notices,
                                 move_number=lambda: self.report.moves_applied + 1)
        self._lift_time: float | None = None  # world time when the last swipe's stylus left the glass
        self._swipe_start = 0.0               # world time when the last swipe began
        self._placed_at = 0.0                 # world time of the last reading that found the board in place
        self._last_q = self.body.view_q

    # ------------------------------------------------------------------ the phone
    def localize(self) -> None:
        """Finds the phone, places it in the robot's model, plans anew from there and sets the viewing
        pose over it."""
        t0, s0 = time.perf_counter(), self.body.world.time
        est = self.localizer.locate()
        self.body.phone_placed()
        self.body.set_view(self.localizer.viewing_q(est.board_pose, seed=self.body.view_q))
        self.referee.localized(self.model.geometry.screen(est.board_pose), self.model.nominal_screen)
        fit = est.fit
        self.report.localizations.append({
            "views": est.views, "scan_poses": est.scan_poses, "touches": len(est.contacts),
            "corner_rms_px": fit.rms_px, "touch_rms_mm": 1e3 * fit.touch_rms_m,
            "focal_scale": fit.focal_scale, "principal_offset_px": fit.principal_offset_px.tolist(),
            "distortion": list(fit.distortion), "sag_mm": (1e3 * est.sag).tolist(), "compute_s": est.compute_s,
            "wall_s": time.perf_counter() - t0, "sim_s": self.body.world.time - s0})

    def prepare(self, plan_swipes: bool = False) -> None:
        """Finds the phone before the game (play() does it unless this was called), and with
        plan_swipes plans the four swipes from the viewing pose (play() plans each at its first use)."""
        with self.body.world.robot_side():
            self.localize()
            if plan_swipes:
                self.view()
                for action in range(4):
                    self.body.plan(action)

    # ------------------------------------------------------------------ perception
    def look(self) -> tuple[BoardReading, np.ndarray]:
        """(reading, image): one hand-camera picture from where the arm is, read."""
        rgb = self.recovery.capture()
        self._last_q = self.body.joints()[0]
        t0 = time.perf_counter()
        # Where the estimate puts the board from these joints: its outline is looked for there first.
        expected = self.localizer.predicted_corners(self._last_q) if self.localizer.estimate is not None else None
        bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)  # the same array, 40x faster
        reading = self.reader.read(bgr, expected=expected)
        self.report.time_split_s["vision"] += time.perf_counter() - t0
        return reading, rgb

    def view(self, q: np.ndarray | None = None) -> None:
        """Moves the arm to the viewing pose (or to q) and lets it settle, watching its joints."""
        self.recovery.move(self.body.view_q if q is None else q)

    def _wait_for_app(self) -> None:
        """Holds until the app's settle time has passed since the last swipe lifted off."""
        if self._lift_time is not None:
            remaining = self.settings.app_settle_s - (self.body.world.time - self._lift_time)
            if remaining > 0:
                self.body.hold(remaining)

    def _hidden(self, reading: BoardReading) -> bool:
        """Does the picture look like something covers the board (a notification banner over the top
        third of the screen)? No board found; a board whose outline is not where the estimate puts it
        and which does not read confidently (a quadrilateral cut by the banner's edge); or a board
        unreadable across its whole top row and nowhere else (a glare patch covers a cell or two)."""
        if not reading.found:
            return True
        if self.localizer.estimate is not None and not reading.confident and \
                self.localizer.moved(self._last_q, reading.corners) > self.settings.localize.moved_px:
            return True
        uncertain = reading.confidence < self.settings.confidence
        return bool(uncertain[0].all() and not uncertain[1:].any())

    def _look_settled(self) -> tuple[BoardReading, int]:
        """(reading, captures): a picture once the app has settled; while the board looks covered,
        waits in place (a banner lasts seconds) unless the picture does not change at all."""
        s = self.settings
        self._wait_for_app()
        waited = 0.0
        captures = 0
        previous = None
        while True:
            reading, rgb = self.look()
            captures += 1
            unchanged = previous is not None and np.array_equal(rgb, previous)
            if not self._hidden(reading) or waited >= s.overlay_wait_s * s.overlay_waits or unchanged:
                return reading, captures
            previous = rgb
            self.report.overlay_waits += 1
            self.body.hold(s.overlay_wait_s)
            waited += s.overlay_wait_s

    def _check_place(self, reading: BoardReading) -> None:
        """A confident reading whose corners lie off the estimate's prediction: the phone moved."""
        if self.localizer.estimate is None or not reading.found:
            return
        if self.localizer.moved(self._last_q, reading.corners) > self.settings.localize.moved_px:
            raise _Relocalize()

    def read_confident(self, prev: np.ndarray | None = None, action: int | None = None) -> tuple[BoardReading, int]:
        """(reading, captures): captures until the reading is usable. Without a previous board: every
        cell confident. After a swipe (prev, action): either the confident reading equals prev (the swipe
        was missed), or it is a legal successor of (prev, action) in which every low-confidence cell is
        one the game's rules fix (a cell of the slid board, not the new tile's cell, which must be read
        confidently). A board that moved in the image is localized again first."""
        moved, failed = [], None
        for _ in range(self.settings.max_relocalizations + 1):
            if failed is not None:
                # The last localization failed (`hard` game 4,000,017, after a nudge: a touch felt no
                # glass where a fit 1.1 degrees off put it, 2.4 mm above it) and left no estimate to
                # read against: localize again, from where the arm is now.
                failed = self._relocalize()
                if failed is not None:
                    continue
            try:
                out = self._read_confident(prev, action)
            except _Relocalize:
                moved.append(self.recovery.notice("board_moved", self._placed_at,
                                                  detail="the board's corners lie off the estimate's prediction"))
                failed = self._relocalize()
                continue
            for n in moved:
                n.recovered = True
            self._placed_at = self.body.world.time
            return out
        raise RobotFailure(f"{self.recovery.where()}: the board keeps moving in the image after "
                           f"{self.settings.max_relocalizations} localizations (board_moved)"
                           + (f"; the last failed: {failed}" if failed else ""))

    def _relocalize(self) -> str | None:
        """Localizes again; None, or why it failed."""
        self.report.relocalizations += 1
        try:
            self.localize()
        except RobotFailure as exc:
            return str(exc)
        return None

    def _read_confident(self, prev, action) -> tuple[BoardReading, int]:
        s = self.settings
        rep = self.report
        last = "no capture"
        slid = legal_successors(prev, action)[0] if prev is not None else None
        captures = 0
        in_place = False  # the next look is from the same pose (the board may have been in motion)
        previous_values = None
        fused = None
        not_found = False
        orbits = 0  # re-captures of this reading so far that went round the board away from a glare
        for attempt in range(s.max_captures):
            if in_place:
                self.body.hold(s.motion_wait_s)
            elif attempt > 0:
                rep.retries["capture"] += 1
                away = away_from_unread(fused, s.confidence)
                if away is None and not_found and self.localizer.estimate is not None:
                    away = away_from_glare(self.body.last_image, self.localizer.predicted_corners(self._last_q))
                self.view(self._recapture_q(away, orbits))
                orbits += away is not None
            else:
                self.view()
            reading, n = self._look_settled()
            captures += n
            if self.exposure.update(self.body.last_image, reading):
                # The board is clipped white (the camera meters the whole frame): the same view again at
                # the exposure the robot set (once a game, as a rule: the light stays).
                reading, n = self._look_settled()
                captures += n
            was_in_place, in_place = in_place, False
            moving = was_in_place and reading.found and not np.array_equal(reading.values, previous_values)
            previous_values = reading.values if reading.found else previous_values
            not_found = not reading.found
            if not reading.found:
                last = f"board not found ({reading.reason})"
                continue
            # Every view of the same board adds what it reads confidently (a glare patch that hides
            # cells in one view lies elsewhere in the next).
            reading = fused = fuse(fused, reading, s.confidence)
            uncertain = reading.confidence < s.confidence
            if prev is not None and np.array_equal(reading.values, prev) and not uncertain.any():
                self._check_place(reading)
                return reading, captures
            if prev is not None and rules.unchanged_only(prev, reading.values, ~uncertain):
                # The cells read confidently are the previous board's and no move explains them: the
                # board did not change (a glare patch hides the rest; the rules fill it in).
                self._check_place(reading)
                rep.model_assisted_reads += 1
                return dataclasses.replace(reading, values=prev.copy()), captures
            if prev is not None and is_successor(prev, action, reading.values):
                spawn_cell = reading.values != slid
                if (uncertain & spawn_cell).any():
                    last = "the new tile's cell is read with low confidence"
                    continue
                if uncertain.any() and rules.unique_successor(prev, action, reading.values, ~uncertain) is None:
                    # What is read confidently fits another outcome too (the gesture applied twice: a
                    # new tile that the second slide moved under the glare): the glare must decide.
                    last = "the cells read with low confidence would tell apart outcomes of the move"
                    continue
                self._check_place(reading)
                if uncertain.any():
                    rep.model_assisted_reads += 1
                return reading, captures
            if prev is not None and uncertain.any():
                filled = rules.unique_successor(prev, action, reading.values, ~uncertain)
                if filled is not None:
                    # The cells read confidently fit one outcome of the move alone: the rules fill the rest.
                    self._check_place(reading)
                    rep.model_assisted_reads += 1
                    return dataclasses.replace(reading, values=filled), captures
            if uncertain.any():
                cells = [f"({r},{c})" for r, c in np.argwhere(uncertain)]
                last = f"low confidence on cells {' '.join(cells)}"
                continue
            if prev is None:
                self._check_place(reading)
                return reading, captures
            if any(is_successor(prev, a, reading.values) for a in range(4) if a != action):
                # Confidently read and legal, but for another direction: the touchscreen registered a
                # different gesture. The camera is the truth; the report counts it.
                self._check_place(reading)
                rep.wrong_gestures += 1
                self.body.plans.pop(action, None)  # that plan misleads the touchscreen: plan it anew
                return reading, captures
            repeats = repeated_successor(prev, action, reading.values)
            if repeats:
                # The swipe registered its gesture `repeats` times: the camera is the truth.
                self._check_place(reading)
                rep.repeated_gestures += repeats - 1
                self.recovery.notice("moved_twice", self._swipe_start, recovered=True,
                                     detail=f"the board moved as {repeats} {game_mod.ACTIONS[action]} moves")
                self.body.plans.pop(action, None)
                return reading, captures
            last = "reading is not a legal successor of the previous board and move"
            # Confident but impossible: perhaps a board in motion. Look again from here, unless the
            # last two looks from here already differed (then from elsewhere after the wait).
            in_place = not was_in_place or moving
        raise RobotFailure(f"move {rep.moves_applied + 1}: no usable reading after {s.max_captures} "
                           f"captures: {last}")

    def _recapture_q(self, away: np.ndarray | None, orbits: int) -> np.ndarray:
        """Where to look from next: with a direction `away` (image px, towards what the pictures so far
        could not read) round the board's centre towards it, a step further at each such re-capture
        of a reading (a wide glare patch needs more than one: Localizer.orbit_q), by the widest of
        those steps whose pose the arm reaches with a joint path that keeps the stylus
        settings.tip_clearance_m over the glass, in the direction asked or, where the arm cannot go
        so far that way, up to 90 degrees beside it (the patch leaves those cells all the same: it
        moves as far, partly sideways); else (no estimate yet, out of reach) Body.recapture_q."""
        if away is not None and self.localizer.estimate is not None and np.linalg.norm(away) > 0:
            q_from = np.asarray(self.body.world.ctrl, dtype=np.float64)[:7]
            steps = min(orbits + 1, int(round(GLARE_ORBIT_MAX_RAD / GLARE_ORBIT_STEP_RAD)))
            for k in range(steps, 0, -1):
                for turn in ORBIT_TURNS_RAD:
                    c, s_ = np.cos(turn), np.sin(turn)
                    towards = np.array([c * away[0] - s_ * away[1], s_ * away[0] + c * away[1]])
                    try:
                        q = self.localizer.orbit_q(towards, k * GLARE_ORBIT_STEP_RAD, seed=self.body.view_q)
                    except ValueError:
                        continue
                    if self.body.tip_clearance(q_from, q) >= self.settings.tip_clearance_m:
                        return q
        return self.body.recapture_q(away=away)

    # ------------------------------------------------------------------ action
    def swipe(self, action: int, fresh: bool = False):
        """(control.SwipeResult, solve seconds) of one swipe for `action`. The loop uses the plan's
        timing only (when the stylus lifts off); the result goes to the referee."""
        t_start = self._swipe_start = self.body.world.time
        result, plan, solve = self.body.swipe(action, fresh)
        phases = np.asarray(plan.phases)
        lifted = np.flatnonzero(phases >= 4)
        knot = lifted[0] if len(lifted) else len(phases)
        self._lift_time = t_start + knot * plan.knot_duration
        return result, solve

    # ------------------------------------------------------------------ the game
    def play(self, max_moves: int = -1, progress: bool = True) -> GameReport:
        rep = self.report
        reach = FirstReach()
        t_start = time.perf_counter()
        self.referee.start()
        self.agent.reset()
        with self.body.world.robot_side():
            try:
                if self.localizer.estimate is None:
                    self.localize()
                reading, _ = self.read_confident()
                board = reading.values
                while max_moves < 0 or rep.moves_applied < max_moves:
                    legal = game_mod.legal_actions(board)
                    if not legal:
                        rep.ended = "game over (the read board has no legal move)"
                        break
                    self.referee.begin_move(board)
                    t0 = time.perf_counter()
                    action = int(self.agent.act(board))
                    rep.time_split_s["policy"] += time.perf_counter() - t0
                    if action not in legal:
                        raise RobotFailure(f"agent chose illegal action {action} on the read board")
                    board = self._move(board, action, more=max_moves < 0 or rep.moves_applied + 1 < max_moves)
                    rep.moves_applied += 1
                    if board is None:
                        break
                    reach.update(int(board.max()), rep.moves_applied)  # of the read board: the robot's own count
                    if progress:
                        print(f"\rmove {rep.moves_applied:4d}  max tile {int(board.max()):5d}  "
                              f"retries capture {rep.retries['capture']} swipe {rep.retries['swipe']}  "
                              f"{rep.moves_applied / (time.perf_counter() - t_start):.2f} moves/s",
                              end="", file=sys.stderr, flush=True)
            except RobotFailure as exc:
                rep.failure = str(exc)
            finally:
                if progress:
                    print(file=sys.stderr)
        rep.first_reach = reach.as_json()
        self.referee.finish()
        rep.wall_s = time.perf_counter() - t_start
        return rep

    def _move(self, board: np.ndarray, action: int, more: bool = True) -> np.ndarray | None:
        """Swipes `action` until the camera sees the board change; returns the new reading, or None when
        the move ended the game as far as the robot can tell. After the first swipe, if more moves may
        follow, the world may inject a fault (the referee's draw; the robot is not told)."""
        s = self.recovery.settings
        captures = 0
        swipes = 0
        ignored = []  # this move's swipes the board did not change for
        while True:
            swipes += 1
            result, solve = self.swipe(action, fresh=swipes > 1)
            if swipes == 1 and more:
                self.referee.between_moves()
            try:
                reading, n = self.read_confident(board, action)
            except RobotFailure:
                if can_end(board, action):
                    # The move can have ended the game, and the screen has become unreadable: it shows
                    # the game-over overlay, which washes the tiles out (the classifier is not made to
                    # read through it). Any other outcome leaves a readable board.
                    if not can_end(board, action, repeats=1):
                        # Applied once the move cannot end the game: the app applied the gesture twice.
                        self.report.repeated_gestures += 1
                        self.recovery.notice("moved_twice", self._swipe_start, recovered=True,
                                             detail=f"the game ended as only two {game_mod.ACTIONS[action]} "
                                                    f"moves can end it")
                    self.referee.end_move(board, action, result, solve, captures, swipes)
                    self.report.ended = "game over (inferred: the last move can end it; the screen is unreadable)"
                    self.referee.inferred_game_over()
                    return None
                raise
            captures += n
            if not np.array_equal(reading.values, board):
                for notice in ignored:
                    notice.recovered = True
                self.referee.end_move(board, action, result, solve, captures, swipes)
                return reading.values  # the move happened
            ignored.append(self.recovery.notice("no_change", self._swipe_start,
                                                detail=f"the board did not change after {game_mod.ACTIONS[action]} "
                                                       f"swipe {swipes}"))
            if swipes >= self.settings.max_swipes:
                raise RobotFailure(f"{self.recovery.where()}: {game_mod.ACTIONS[action]} swipe not registered "
                                   f"after {swipes} attempts (no_change: the touches lost, or an app that does "
                                   f"not respond)")
            self.report.retries["swipe"] += 1
            glass_moved = False
            if len(ignored) == 1 and self.localizer.estimate is not None:
                # The first swipe of this move the board ignored: perhaps the glass under the board lies
                # off the estimate's plane (the stylus missed it, or pressed so hard that it stuck).
                # Feel it there; a touch the panel lost or a frozen app leave it where it was.
                shift = self.localizer.refeel()
                self.report.glass_refelt.append(round(1e3 * shift, 3))
                glass_moved = bool(shift)
                if shift:
                    self.body.phone_placed()
            if not glass_moved and len(ignored) <= 2:
                # The glass lies where it is believed, and the board ignored the
                # swipe: the true arm may stop a few tenths of a millimetre short of the glass on this
                # direction's path. Its next swipes press deeper (a lost touch or a frozen app do not mind).
                self.body.press_deeper(action, self.settings.retry_press_step_m, self.settings.retry_press_max_m)
            if len(ignored) >= 2:
                self.body.hold(s.freeze_wait_s)  # twice in a row: the app may have frozen
