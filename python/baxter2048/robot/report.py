"""The record of one robot game: per move and for the whole game, as `play --json` writes it. The
robot's own figures are filled by the player; the columns of ground truth (true boards, score, max
tile, touch outcomes) only by the referee."""

from __future__ import annotations

from dataclasses import dataclass, field

TIME_STAGES = ("move_to_view", "render", "vision", "policy", "solve", "swipe")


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
    repeated_gestures: int = 0     # extra registrations of a swipe's gesture (the board moved more than once)
    overlay_waits: int = 0         # looks that saw no board and waited in place (a banner, the app)
    relocalizations: int = 0       # the board moved in the image: the phone was found again
    glass_refelt: list = field(default_factory=list)  # mm: the glass felt again after an ignored swipe
    game_over_inferred_correctly: bool | None = None  # report only: the true game agrees
    time_split_s: dict = field(default_factory=lambda: dict.fromkeys(TIME_STAGES, 0.0))
    # The robot's own account of finding the phone: per localization, its views, scan poses, touches,
    # fit residuals and seconds (robot-side figures; the errors against the truth are in `reality`).
    localizations: list = field(default_factory=list)
    reality: dict = field(default_factory=dict)  # the drawn reality and, under "phone", the referee's errors
    # The faults: per class of faults.FAULT_CLASSES {"injected", "detected", "recovered", "unobservable"}
    # (the referee's: what the world injected, matched with the robot's notices; unobservable: took
    # effect without a trace the robot could sense, e.g. a double gesture whose second slide moved
    # nothing), and "unmatched": the robot's notices no injected fault explains, by symptom.
    faults: dict = field(default_factory=dict)
    fault_notices: list = field(default_factory=list)  # the robot's own log: recovery.Notice per symptom seen

    def to_json(self) -> dict:
        d = dict(self.__dict__)
        d["moves"] = [m.__dict__ for m in self.moves]
        d["fault_notices"] = [n.to_json() for n in self.fault_notices]
        return d
