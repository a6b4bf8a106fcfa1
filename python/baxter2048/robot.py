"""The robot plays: hand camera -> board reading -> policy -> iLQR swipe -> touchscreen -> game.

One move of `RobotPlayer`:
  1. move the arm to the viewing pose (a smooth joint trajectory through the world's servos) and let
     it settle;
  2. render the hand camera and `vision.read_board` it; if the board is not found or any tile is below
     the confidence threshold, re-capture from a slightly different pose (the camera pose shifted a
     few mm and tilted a little, by IK), at most `max_captures` times, then fail clearly;
  3. verify: the reading must be a legal successor of the previous reading under the previous action
     (the slid board plus one new 2 or 4). A reading equal to the previous one means the swipe was
     missed: swipe again. Anything else is re-captured;
  4. the policy picks a legal action on the *read* board;
  5. the iLQR swipe for that direction (planned once per direction from the viewing pose, then
     warm-started from the arm's actual state) is executed in MuJoCo with its feedback gains; the
     touchscreen turns the contacts into a gesture, which alone steps the game and redraws the phone.

The true game state is never read by the loop; it is read only for the report (`true_board`,
`misreads_applied`).
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from baxter2048 import game as game_mod
from baxter2048 import sim, vision


class RobotFailure(RuntimeError):
    """The robot could not go on (board unreadable, swipes keep failing, ...); says why and where."""


@dataclass
class RobotSettings:
    max_captures: int = 6          # captures per reading before giving up
    max_swipes: int = 4            # attempts at one move before giving up
    confidence: float = vision.CONFIDENCE_THRESHOLD
    move_time_s: float = 0.45      # joint-space move back to the viewing pose
    settle_s: float = 0.15         # hold at the viewing pose before the picture
    recapture_shift_m: float = 0.004   # camera offset of a re-capture pose (random direction)
    recapture_tilt_rad: float = 0.02   # and tilt
    # Each direction is planned once, from the viewing pose, and reused: the arm starts every swipe
    # from (almost) the same state and the plan's feedback gains absorb the difference. A swipe the
    # camera says was missed is re-planned, warm-started, from the arm's actual state.
    replan_every_move: bool = False
    planner_threads: int = 2
    max_iterations: int = 15


@dataclass
class MoveRecord:
    true_board: list
    read_board: list
    action: int
    registered: str | None
    peak_force_n: float
    solve_s: float
    captures: int = 1
    swipes: int = 1


@dataclass
class GameReport:
    seed: int
    agent: str
    max_tile: int = 0
    score: int = 0
    moves_applied: int = 0
    misreads_applied: int = 0
    retries: dict = field(default_factory=lambda: {"capture": 0, "swipe": 0})
    unsafe_touches: int = 0
    wall_s: float = 0.0
    sim_s: float = 0.0
    moves: list = field(default_factory=list)
    first_reach: dict = field(default_factory=dict)
    failure: str | None = None
    ended: str | None = None       # how the game ended when it did not fail
    model_assisted_reads: int = 0  # readings accepted with low-confidence cells that the rules fix
    wrong_gestures: int = 0        # swipes whose board change was another direction's
    game_over_inferred_correctly: bool | None = None  # report only: the true game agrees
    time_split_s: dict = field(default_factory=lambda: {"move_to_view": 0.0, "render": 0.0, "vision": 0.0,
                                                        "policy": 0.0, "solve": 0.0, "swipe": 0.0})

    def to_json(self) -> dict:
        d = dict(self.__dict__)
        d["moves"] = [m.__dict__ for m in self.moves]
        return d


def min_jerk(q0: np.ndarray, q1: np.ndarray, duration: float, knot: float = 0.012) -> np.ndarray:
    """Joint targets from q0 to q1 along a minimum-jerk profile, one a knot."""
    n = max(1, int(round(duration / knot)))
    s = (np.arange(1, n + 1) / n)[:, None]
    return q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def legal_successors(prev: np.ndarray, action: int) -> tuple[np.ndarray, bool]:
    """(slid board, moved) for a board and an action."""
    after, _ = game_mod.slide(prev, action)
    return after, not np.array_equal(after, prev)


def terminal_successors(prev: np.ndarray, action: int) -> tuple[int, int]:
    """(terminal, total): how many of the boards (prev, action) can lead to (any empty cell of the
    slid board, a 2 or a 4) have no legal move."""
    after, moved = legal_successors(prev, action)
    if not moved:
        return 0, 0
    terminal = total = 0
    for r, c in np.argwhere(after == 0):
        for v in (2, 4):
            b = after.copy()
            b[r, c] = v
            total += 1
            terminal += not game_mod.legal_actions(b)
    return terminal, total


def is_successor(prev: np.ndarray, action: int, reading: np.ndarray) -> bool:
    """Is `reading` the board `prev` slid by `action` with one new 2 or 4 in an empty cell?"""
    after, moved = legal_successors(prev, action)
    if not moved:
        return False
    diff = reading != after
    if diff.sum() != 1:
        return False
    r, c = np.argwhere(diff)[0]
    return after[r, c] == 0 and reading[r, c] in (2, 4)


class RobotPlayer:
    """One robot, one phone, one game. `agent` has reset() and act(board) -> action."""

    def __init__(self, agent, seed: int = 0, agent_name: str = "agent", settings: RobotSettings | None = None,
                 reader: vision.BoardReader | None = None, video=None, plans: dict | None = None):
        from baxter2048 import control, kinematics

        self.settings = settings or RobotSettings()
        self.agent = agent
        self.agent_name = agent_name
        self.seed = seed
        self.rng = np.random.default_rng(seed ^ 0x0B0)
        self.game = game_mod.Game(seed)
        self.world = sim.World(game=self.game)
        self.reader = reader or vision.default_reader()
        self.video = video
        self.camera_arm = kinematics.Arm(tip="right_hand_camera")
        self.view_q = np.asarray(sim.VIEWING_Q, dtype=np.float64)
        self.view_pose = self.camera_arm.fk(self.view_q)
        self.world.set_qpos(self.view_q)
        self.world.step(1, ctrl=self.view_q)
        self.controller = control.SwipeController(self.world, threads=self.settings.planner_threads,
                                                  max_iterations=self.settings.max_iterations)
        # Swipe plans by action. Every game starts from the same viewing pose in the same scene, so a
        # caller may share one dict across players (the plans are data; any world of the scene runs them).
        self._plans: dict[int, object] = plans if plans is not None else {}
        self.report = GameReport(seed=seed, agent=agent_name)

    # ------------------------------------------------------------------ arm motion and camera
    def _arm_q(self) -> np.ndarray:
        return np.asarray(self.world.qpos[:7], dtype=np.float64)

    def _recapture_q(self) -> np.ndarray:
        """A viewing pose a few mm and a degree off the nominal one, solved by IK."""
        s = self.settings
        shift = self.rng.normal(size=3)
        shift *= s.recapture_shift_m / np.linalg.norm(shift)
        axis = self.rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = s.recapture_tilt_rad
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rot = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
        pose = self.view_pose.copy()
        pose[:3, :3] = pose[:3, :3] @ rot
        pose[:3, 3] += shift
        return self.camera_arm.ik(pose, self.view_q)

    def move_to(self, q_target: np.ndarray) -> None:
        t0 = time.perf_counter()
        s = self.settings
        traj = min_jerk(np.asarray(self.world.ctrl, dtype=np.float64)[:7], q_target, s.move_time_s)
        hold = np.repeat(q_target[None], max(1, int(round(s.settle_s / 0.012))), axis=0)
        touches = self.world.follow(np.vstack([traj, hold]))
        self._count_unsafe(touches)
        self.report.time_split_s["move_to_view"] += time.perf_counter() - t0

    def capture(self) -> tuple[vision.BoardReading, np.ndarray]:
        t0 = time.perf_counter()
        rgb = self.world.hand_image()
        t1 = time.perf_counter()
        reading = self.reader.read(np.ascontiguousarray(rgb[..., ::-1]))
        t2 = time.perf_counter()
        self.report.time_split_s["render"] += t1 - t0
        self.report.time_split_s["vision"] += t2 - t1
        if self.video is not None:
            self.video.add(self.world, rgb)
        return reading, rgb

    def read_confident(self, prev: np.ndarray | None = None, action: int | None = None) -> vision.BoardReading:
        """Captures until the reading is usable. Without a previous board: every cell confident.
        After a swipe (prev, action): either the confident reading equals prev (the swipe was missed),
        or it is a legal successor of (prev, action) in which every low-confidence cell is one the game's
        rules fix (a cell of the slid board, not the new tile's cell, which must be read confidently)."""
        s = self.settings
        last = "no capture"
        slid = legal_successors(prev, action)[0] if prev is not None else None
        for attempt in range(s.max_captures):
            if attempt > 0:
                self.report.retries["capture"] += 1
                self.move_to(self._recapture_q())
            else:
                self.move_to(self.view_q)
            reading, _ = self.capture()
            self._captures = attempt + 1
            if not reading.found:
                last = f"board not found ({reading.reason})"
                continue
            uncertain = reading.confidence < s.confidence
            if prev is not None and np.array_equal(reading.values, prev) and not uncertain.any():
                return reading
            if prev is not None and is_successor(prev, action, reading.values):
                spawn_cell = reading.values != slid
                if not (uncertain & spawn_cell).any():
                    if uncertain.any():
                        self.report.model_assisted_reads += 1
                    return reading
                last = "the new tile's cell is read with low confidence"
                continue
            if uncertain.any():
                cells = [f"({r},{c})" for r, c in np.argwhere(uncertain)]
                last = f"low confidence on cells {' '.join(cells)}"
                continue
            if prev is None:
                return reading
            if any(is_successor(prev, a, reading.values) for a in range(4) if a != action):
                # Confidently read and legal, but for another direction: the touchscreen registered a
                # different gesture. The camera is the truth; the report counts it.
                self.report.wrong_gestures += 1
                return reading
            last = "reading is not a legal successor of the previous board and move"
        raise RobotFailure(f"move {self.report.moves_applied + 1}: no usable reading after {s.max_captures} "
                           f"captures: {last}")

    # ------------------------------------------------------------------ swipes
    def plan(self, action: int, fresh: bool = False):
        t0 = time.perf_counter()
        cached = self._plans.get(action)
        if cached is None:
            plan = self.controller.plan(action)
        elif fresh or self.settings.replan_every_move:
            plan = self.controller.replan(cached, 0)
        else:
            plan = cached
        self._plans[action] = plan
        solve = time.perf_counter() - t0
        self.report.time_split_s["solve"] += solve
        return plan, solve

    def swipe(self, action: int, fresh: bool = False):
        plan, solve = self.plan(action, fresh)
        screen_before = None
        if self.video is not None and self.world.game is not None:
            from baxter2048 import display

            screen_before = display.draw_game(self.world.game, layout=self.world.layout)
        t0 = time.perf_counter()
        result = self.controller.execute(plan)
        self.report.time_split_s["swipe"] += time.perf_counter() - t0
        self.report.unsafe_touches += sum(1 for t in result.touches if t.get("unsafe"))
        if self.video is not None:
            self.video.add_swipe(self.world, result, screen_before)
        return result, solve

    def _count_unsafe(self, touches) -> None:
        self.report.unsafe_touches += sum(1 for t in touches if t.unsafe)

    # ------------------------------------------------------------------ the game
    def play(self, max_moves: int = -1, progress: bool = True) -> GameReport:
        rep = self.report
        t_start = time.perf_counter()
        sim_start = self.world.time
        self.agent.reset()
        try:
            reading = self.read_confident()
            board = reading.values
            while max_moves < 0 or rep.moves_applied < max_moves:
                legal = game_mod.legal_actions(board)
                if not legal:
                    rep.ended = "game over (the read board has no legal move)"
                    break
                true_board = self.game.board.copy()  # report only
                if not np.array_equal(true_board, board):
                    rep.misreads_applied += 1
                t0 = time.perf_counter()
                action = int(self.agent.act(board))
                rep.time_split_s["policy"] += time.perf_counter() - t0
                if action not in legal:
                    raise RobotFailure(f"agent chose illegal action {action} on the read board")
                captures = 0
                swipes = 0
                while True:
                    swipes += 1
                    result, solve = self.swipe(action, fresh=swipes > 1)
                    prev = board
                    try:
                        reading = self.read_confident(prev, action)
                    except RobotFailure:
                        if terminal_successors(prev, action)[0] > 0:
                            # The move can have ended the game, and the screen has become unreadable: it
                            # shows the game-over overlay, which washes the tiles out (the classifier
                            # is not made to read through it). Any other outcome leaves a readable board.
                            rep.moves_applied += 1
                            rep.moves.append(MoveRecord(true_board=true_board.tolist(), read_board=prev.tolist(),
                                                        action=action, registered=result.gesture,
                                                        peak_force_n=float(result.peak_force_n),
                                                        solve_s=float(solve), captures=captures, swipes=swipes))
                            rep.ended = "game over (inferred: the last move can end it; the screen is unreadable)"
                            rep.game_over_inferred_correctly = bool(self.game.over)  # report only
                            reading = None
                            break
                        raise
                    captures += self._captures
                    if not np.array_equal(reading.values, prev):
                        break  # the move happened
                    if swipes >= self.settings.max_swipes:
                        raise RobotFailure(f"move {rep.moves_applied + 1}: {game_mod.ACTIONS[action]} swipe "
                                           f"not registered after {swipes} attempts")
                    rep.retries["swipe"] += 1
                if reading is None:
                    break
                board = reading.values
                rep.moves_applied += 1
                rep.moves.append(MoveRecord(true_board=true_board.tolist(), read_board=prev.tolist(),
                                            action=action, registered=result.gesture,
                                            peak_force_n=float(result.peak_force_n), solve_s=float(solve),
                                            captures=captures, swipes=swipes))
                t = int(board.max())
                while t >= 2 and str(t) not in rep.first_reach:
                    rep.first_reach[str(t)] = rep.moves_applied
                    t //= 2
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
        rep.max_tile = self.game.max_tile
        rep.score = self.game.score
        rep.wall_s = time.perf_counter() - t_start
        rep.sim_s = self.world.time - sim_start
        return rep


# ---------------------------------------------------------------------- video
class VideoRecorder:
    """Third-person frames with the hand-camera view inset, written as .mp4 (imageio-ffmpeg) or .gif."""

    def __init__(self, path: str, width: int = 480, height: int = 360, fps: int = 10, swipe_frames: int = 6):
        self.path, self.width, self.height, self.fps = path, width, height, fps
        self.swipe_frames = swipe_frames
        self.frames: list[np.ndarray] = []
        self._last_hand = None

    def _compose(self, world, hand_rgb) -> np.ndarray:
        frame = world.render(sim.OVERVIEW_CAMERA, self.width, self.height).copy()
        if hand_rgb is not None:
            h, w = hand_rgb.shape[:2]
            step = max(1, int(np.ceil(w / (self.width // 3))))
            inset = hand_rgb[::step, ::step]
            ih, iw = inset.shape[:2]
            frame[4:4 + ih, self.width - iw - 4:self.width - 4] = inset
        return frame

    def add(self, world, hand_rgb=None) -> None:
        if hand_rgb is not None:
            self._last_hand = hand_rgb
        self.frames.append(self._compose(world, self._last_hand))

    def add_swipe(self, world, result, screen_before=None) -> None:
        """Frames of the swipe just executed: the arm re-posed at the recorded joint angles (one qpos a
        knot), the phone showing `screen_before` until the touch that moved the game lifted off."""
        qpos = getattr(result, "qpos", None)
        if qpos is None or len(qpos) == 0:
            self.add(world)
            return
        state = world.get_state()
        lift = min((t["time_up"] for t in result.touches if t.get("gesture", -1) >= 0), default=np.inf)
        per_knot = max(1, len(result.time) // len(qpos))
        shown_before = False
        for k in np.linspace(0, len(qpos) - 1, self.swipe_frames).astype(int):
            before = screen_before is not None and result.time[min(len(result.time) - 1, (k + 1) * per_knot - 1)] < lift
            if before != shown_before:
                world.set_screen(screen_before) if before else world.show_game()
                shown_before = before
            world.set_qpos(qpos[k])
            self.add(world)
        if shown_before:
            world.show_game()
        world.set_state(state)

    def write(self) -> None:
        import imageio.v2 as imageio

        if not self.frames:
            return
        if self.path.endswith(".gif"):
            imageio.mimsave(self.path, self.frames, duration=1.0 / self.fps, loop=0)
        else:
            imageio.mimsave(self.path, self.frames, fps=self.fps, macro_block_size=8)


# ---------------------------------------------------------------------- commands
_SHARED_PLANS: dict[int, object] = {}  # per process: the four swipes are planned once


def play_game(agent_name: str = "dqn", seed: int = 0, max_moves: int = -1, video: str | None = None,
              progress: bool = True, settings: RobotSettings | None = None, share_plans: bool = True) -> GameReport:
    from baxter2048.agents import make_agent

    agent = make_agent(agent_name, seed=seed)
    recorder = VideoRecorder(video) if video else None
    player = RobotPlayer(agent, seed=seed, agent_name=agent_name, settings=settings, video=recorder,
                         plans=_SHARED_PLANS if share_plans else None)
    rep = player.play(max_moves=max_moves, progress=progress)
    if recorder is not None:
        recorder.write()
    return rep


def play_command(args) -> int:
    rep = play_game(args.agent or "dqn", args.seed, args.max_moves, args.video)
    over = rep.failure is None and rep.moves_applied != args.max_moves
    status = f"failed: {rep.failure}" if rep.failure else ("game over" if over else "stopped at --max-moves")
    print(f"{status}: max tile {rep.max_tile}, "
          f"score {rep.score}, {rep.moves_applied} moves, misreads applied {rep.misreads_applied}, "
          f"retries {rep.retries}, unsafe touches {rep.unsafe_touches}, {rep.wall_s:.1f} s wall, "
          f"{rep.sim_s:.1f} s simulated")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rep.to_json(), f, indent=1)
    return 1 if rep.failure else 0


_GAMES_IN_PROCESS = 0


def _rss_mb() -> float:
    """Resident set size of this process now (Linux /proc), in MB."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def _robot_game(job) -> dict:
    global _GAMES_IN_PROCESS
    agent_name, seed, max_moves = job
    import gc

    import torch

    torch.set_num_threads(1)
    rep = play_game(agent_name, seed, max_moves, progress=False,
                    settings=RobotSettings(planner_threads=1))
    d = rep.to_json()
    d.pop("moves")
    del rep
    gc.collect()
    _GAMES_IN_PROCESS += 1
    # Memory per worker after each game: a leak in the C++ core or the loop shows as steady growth.
    d["worker"] = {"pid": os.getpid(), "game_index": _GAMES_IN_PROCESS, "rss_mb": _rss_mb()}
    return d


def rss_growth(records: list[dict]) -> dict:
    """Per worker: RSS after its first game and its last, and the growth between them (fraction)."""
    by_pid: dict[int, list[tuple[int, float]]] = {}
    for r in records:
        w = r.get("worker")
        if w:
            by_pid.setdefault(w["pid"], []).append((w["game_index"], w["rss_mb"]))
    out = {}
    for pid, xs in sorted(by_pid.items()):
        xs.sort()
        first, last = xs[0][1], xs[-1][1]
        out[str(pid)] = {"games": len(xs), "rss_first_mb": first, "rss_last_mb": last,
                         "rss_max_mb": max(x[1] for x in xs), "growth": (last - first) / first}
    return out


def evaluate_command(args) -> int:
    """Robot column beside the simulator column on the same seeds (Tables I and II).

    With --records PATH each finished robot game is appended to PATH as it ends, and a rerun with the
    same PATH plays only the seeds not yet in it (a long evaluation survives an interruption)."""
    import multiprocessing as mp

    from tqdm import tqdm

    from baxter2048 import evaluate

    sim_summary = evaluate.evaluate(args.agent, args.games, args.seed, args.workers, args.max_moves,
                                    progress=not args.quiet)
    seeds = set(range(args.seed, args.seed + args.games))
    records = []
    if args.records and os.path.exists(args.records):
        with open(args.records) as f:
            done = [json.loads(line) for line in f if line.strip()]
        records = [r for r in done if r["seed"] in seeds and r["agent"] == args.agent]
    todo = sorted(seeds - {r["seed"] for r in records})
    jobs = [(args.agent, s, args.max_moves) for s in todo]
    bar = tqdm(total=args.games, initial=args.games - len(todo), desc=f"robot {args.agent}", unit="game",
               disable=args.quiet, file=sys.stderr)
    sink = open(args.records, "a") if args.records else None
    try:
        with mp.get_context("spawn").Pool(max(1, args.workers)) as pool:
            for r in pool.imap_unordered(_robot_game, jobs):
                records.append(r)
                if sink:
                    sink.write(json.dumps(r) + "\n")
                    sink.flush()
                bar.update()
    finally:
        if sink:
            sink.close()
    bar.close()
    records.sort(key=lambda r: r["seed"])
    robot_records = [{"seed": r["seed"], "score": r["score"], "moves": r["moves_applied"],
                      "max_tile": r["max_tile"], "first_reach": {int(k): v for k, v in r["first_reach"].items()},
                      "decision_s": r["time_split_s"]["policy"]} for r in records]
    robot_summary = evaluate.summarize(args.agent + "@robot", args.seed, robot_records)
    out = {"simulator": sim_summary, "robot": robot_summary,
           "difference_pp": {k: 100 * (robot_summary["reach"][k] - sim_summary["reach"][k])
                             for k in ("128", "256", "512", "1024", "2048")},
           "misreads_applied": sum(r["misreads_applied"] for r in records),
           "unsafe_touches": sum(r["unsafe_touches"] for r in records),
           "failures": [r["failure"] for r in records if r["failure"]],
           "retries": {k: sum(r["retries"][k] for r in records) for k in ("capture", "swipe")},
           "worker_rss": rss_growth(records)}
    print(f"{'tile':>6} {'simulator %':>12} {'robot %':>9} {'diff pp':>8} {'sim moves':>10} {'robot moves':>12}")
    for k in ("128", "256", "512", "1024", "2048"):
        sm, rm = sim_summary["moves_to_reach"][k], robot_summary["moves_to_reach"][k]
        print(f"{k:>6} {100 * sim_summary['reach'][k]:>12.2f} {100 * robot_summary['reach'][k]:>9.2f} "
              f"{out['difference_pp'][k]:>8.2f} {'-' if sm is None else f'{sm:.1f}':>10} "
              f"{'-' if rm is None else f'{rm:.1f}':>12}")
    print(f"misreads applied {out['misreads_applied']}, unsafe touches {out['unsafe_touches']}, "
          f"failures {len(out['failures'])}, retries {out['retries']}")
    for pid, w in out["worker_rss"].items():
        print(f"worker {pid}: {w['games']} games, RSS {w['rss_first_mb']:.0f} MB after its first, "
              f"{w['rss_last_mb']:.0f} MB after its last ({100 * w['growth']:+.1f} %)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0
