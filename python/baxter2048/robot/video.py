"""A video of a robot game: third-person frames with the hand camera's view inset, written as .mp4
(imageio-ffmpeg) or .gif. It watches from the world's side: it renders the overview camera and draws
the phone's screen as it was before a swipe."""

from __future__ import annotations

import numpy as np

from baxter2048 import display, sim


class VideoRecorder:
    def __init__(self, path: str, width: int = 480, height: int = 360, fps: int = 10, swipe_frames: int = 6):
        self.path, self.width, self.height, self.fps = path, width, height, fps
        self.swipe_frames = swipe_frames
        self.frames: list[np.ndarray] = []
        self._last_hand = None
        self._screen_before = None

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

    def before_swipe(self, world) -> None:
        """Keeps the phone's screen as it is now, to show it during the swipe until the touch lifts."""
        self._screen_before = display.draw_game(world.game, layout=world.layout) if world.game is not None else None

    def add_swipe(self, world, result) -> None:
        """Frames of the swipe just executed: the arm re-posed at the recorded joint angles (one qpos a
        knot), the phone showing the screen kept by before_swipe until the touch that moved the game
        lifted off."""
        screen_before, self._screen_before = self._screen_before, None
        qpos = getattr(result, "qpos", None)
        if qpos is None or len(qpos) == 0:
            self.add(world)
            return
        state = world.get_state()
        lift = min((t.time_up for t in result.touches if t.gesture >= 0), default=np.inf)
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
        import imageio.v2 as imageio  # only when a video is written

        if not self.frames:
            return
        if self.path.endswith(".gif"):
            imageio.mimsave(self.path, self.frames, duration=1.0 / self.fps, loop=0)
        else:
            imageio.mimsave(self.path, self.frames, fps=self.fps, macro_block_size=8)
