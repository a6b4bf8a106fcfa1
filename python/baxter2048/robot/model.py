"""The robot's own model of its world: a second `sim.World` of the nominal scene (never the true one),
in which the phone is moved to where the robot believes it is. The swipe planner plans on it: its
ScreenFrame and its contact physics are the robot's belief, not the world's truth.

`BoardGeometry` relates the board the camera sees to the glass and the phone: the board's side and
its centre on the glass follow from the display layout and the glass' pixel grid (the robot's own
knowledge of the app), the phone's body from the nominal model.
"""

from __future__ import annotations

import numpy as np

from baxter2048 import display, sim


class BoardGeometry:
    """The board (the game's 4x4 grid) on the glass of a ScreenFrame. Board frame: origin at the
    board's centre on the glass, x the screen's right, y its up, z out of the glass."""

    def __init__(self, screen: sim.ScreenFrame, layout: display.Layout = display.LAYOUT):
        x0, y0, x1, y1 = layout.board_px
        self.width_px, self.height_px = int(screen.width_px), int(screen.height_px)
        self.half_width, self.half_height = float(screen.half_width), float(screen.half_height)
        self.pitch = 2.0 * self.half_width / self.width_px  # m per screen pixel
        self.side = (x1 - x0) * self.pitch
        # The board's centre from the glass' centre, along right and up.
        self.offset = np.array([((x0 + x1) / 2) * self.pitch - self.half_width,
                                self.half_height - ((y0 + y1) / 2) * self.pitch])

    def board_pose(self, screen: sim.ScreenFrame) -> np.ndarray:
        """4x4: the board's frame of a glass at `screen`."""
        out = np.eye(4)
        out[:3, 0], out[:3, 1], out[:3, 2] = screen.right, screen.up, screen.normal
        out[:3, 3] = np.asarray(screen.center) + self.offset[0] * out[:3, 0] + self.offset[1] * out[:3, 1]
        return out

    def screen(self, board_pose: np.ndarray) -> sim.ScreenFrame:
        """The ScreenFrame of the glass whose board lies at `board_pose`."""
        f = sim.ScreenFrame()
        r = np.asarray(board_pose, dtype=np.float64)
        f.right, f.up, f.normal = r[:3, 0].copy(), r[:3, 1].copy(), r[:3, 2].copy()
        f.center = r[:3, 3] - self.offset[0] * r[:3, 0] - self.offset[1] * r[:3, 1]
        f.half_width, f.half_height = self.half_width, self.half_height
        f.width_px, f.height_px = self.width_px, self.height_px
        return f

    def point(self, board_pose: np.ndarray, x_px: float, y_px: float) -> np.ndarray:
        """The glass' point under screen pixel (x, y) of a board at `board_pose` (base frame)."""
        local = np.array([x_px * self.pitch - self.half_width - self.offset[0],
                          self.half_height - y_px * self.pitch - self.offset[1], 0.0])
        return board_pose[:3, :3] @ local + board_pose[:3, 3]


class RobotModel:
    """The robot's nominal world (scene: the nominal scene file, as the true world was built from)."""

    def __init__(self, scene=None, layout: display.Layout = display.LAYOUT):
        self.world = sim.World(scene=scene, layout=layout)
        self.nominal_screen = self.world.screen_frame
        self.geometry = BoardGeometry(self.nominal_screen, layout)
        self.nominal_board = self.geometry.board_pose(self.nominal_screen)
        self.nominal_phone = np.asarray(self.world.body_pose("phone"), dtype=np.float64)
        self._phone_in_board = np.linalg.inv(self.nominal_board) @ self.nominal_phone
        self.board = self.nominal_board.copy()
        self.touch_offset: float | None = None  # see Localizer.touch_offset

    @property
    def screen(self) -> sim.ScreenFrame:
        """The glass where the robot believes it is."""
        return self.world.screen_frame

    def place_phone(self, board_pose: np.ndarray, aim=(0.0, 0.0, 0.0)) -> sim.ScreenFrame:
        """Moves the model's phone so that its board lies at `board_pose` shifted by `aim` (m, base
        frame: where the model's arm, which goes where it is sent, must aim for the true arm to meet
        the glass -- minus the true arm's sag, touch.Contact.sag); returns the model's glass."""
        self.board = np.asarray(board_pose, dtype=np.float64).copy()
        placed = self.board.copy()
        placed[:3, 3] += np.asarray(aim, dtype=np.float64)
        self.world.core.set_body_pose("phone", placed @ self._phone_in_board)
        return self.world.screen_frame

    def sync_arm(self, q: np.ndarray, qdot: np.ndarray, ctrl: np.ndarray) -> None:
        """The model's arm in the measured state (encoders and the robot's own joint targets)."""
        self.world.set_state({"time": self.world.time, "qpos": q, "qvel": qdot, "ctrl": ctrl})
