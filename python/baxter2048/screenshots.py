"""The README's pictures of the world: the phone's screen, the hand camera's view from the viewing pose
and the third-person view with the stylus over the board.

    python -m baxter2048.screenshots --screenshots docs/images
"""

from __future__ import annotations

from pathlib import Path

from baxter2048 import _core, display, game, sim


def save_screenshots(folder, seed: int = 0, moves: int = 60) -> list[Path]:
    """display.png (the phone's screen, half size), hand_camera.png (the viewing pose's hand-camera
    image) and overview.png (the third-person camera, the stylus on the screen) of a game after
    `moves` seeded random moves."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    g = game.Game(seed=seed)
    for _ in game.random_moves(g, seed, moves):
        pass
    world = sim.World(game=g)
    screen = display.draw_game(g)
    out = [folder / "display.png", folder / "hand_camera.png", folder / "overview.png"]
    Image.fromarray(screen).resize((screen.shape[1] // 2, screen.shape[0] // 2), Image.LANCZOS).save(out[0])
    world.set_qpos(sim.VIEWING_Q)
    Image.fromarray(world.hand_image(*sim.HAND_CAMERA_SIZE)).save(out[1])
    ik = _core.control.ArmIk(world.core, "stylus_tip")
    x0, y0, x1, y1 = world.layout.board_px
    above = world.pixel_to_world((x0 + x1) / 2, (y0 + y1) / 2) + 0.004 * world.screen_frame.normal
    world.set_qpos(ik.solve(above, -world.screen_frame.normal, sim.VIEWING_Q).q)
    Image.fromarray(world.render(sim.OVERVIEW_CAMERA, 640, 480)).save(out[2])
    return out


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="Write the README pictures of the world.")
    ap.add_argument("--screenshots", default="docs/images", help="folder for display/hand_camera/overview.png")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    for p in save_screenshots(a.screenshots, seed=a.seed):
        print(p)
