"""The images of a `train-digits` run as one numbered list, rendered here or on workers (--backend
local|ray, --workers): training views 0 .. train - 1, then the stylus views, then the held-out test
views. Item i is rendered from its own seeds alone (views.render_views, harvest.stylus_views), so
any worker renders it to the same pixels; the harvest, which draws its augmentation from one
generator in image order, stays in the caller and takes the images in that order: the training
tiles are the same bit for bit whatever the backend and the number of workers.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from baxter2048.vision.hand_camera import HandCameraSource
from baxter2048.vision.harvest import stylus_view_at, stylus_views
from baxter2048.vision.sources import resolve_source
from baxter2048.vision.views import TEST_SEED_OFFSET, random_board, render_views


@dataclass(frozen=True)
class ImagePlan:
    requested: str  # the --source asked for (auto, camera, ...)
    kind: str       # what it resolved to here (a worker must resolve it alike)
    seed: int
    train: int      # training views
    stylus: int     # stylus views
    test: int       # held-out test views (seed + TEST_SEED_OFFSET)

    @property
    def total(self) -> int:
        return self.train + self.stylus + self.test


def stylus_camera(source, test_source) -> HandCameraSource:
    """The hand camera the stylus views are taken with (the test source's, else the mix's)."""
    return test_source if isinstance(test_source, HandCameraSource) else source.camera


def view_at(source, seed: int, i: int):
    """View i of render_views(source, seed, ...), alone."""
    rng = np.random.default_rng([seed, i])
    return source.view(random_board(rng), rng)


def renderer(plan: ImagePlan):
    """The executor's factory: the sources built in the worker (MuJoCo worlds of its own) and
    render(i) -> item i of the plan (a View, or a stylus view's (View, coverage))."""
    kind, source, test_source = resolve_source(plan.requested)
    if kind != plan.kind:
        raise RuntimeError(f"train-digits: a worker's image source resolved to {kind!r}, not {plan.kind!r} as in the "
                           "driver (it cannot render the MuJoCo world?)")
    cam = stylus_camera(source, test_source) if plan.stylus else None

    def render(i: int):
        if i < plan.train:
            return view_at(source, plan.seed, i)
        if i < plan.train + plan.stylus:
            return stylus_view_at(cam, plan.seed, i - plan.train)
        return view_at(test_source, plan.seed + TEST_SEED_OFFSET, i - plan.train - plan.stylus)

    return render


def images(plan: ImagePlan, source, test_source, *, workers: int = 1, backend: str = "local",
           address: str | None = None) -> Iterator:
    """Every item of the plan, in order: rendered here with the caller's sources (one local worker),
    else on the executor's workers (each with its own sources), at most a few items a worker ahead
    of the caller."""
    if backend == "local" and workers == 1:
        yield from render_views(source, plan.seed, plan.train)
        if plan.stylus:
            yield from stylus_views(stylus_camera(source, test_source), plan.seed, plan.stylus)
        yield from render_views(test_source, plan.seed + TEST_SEED_OFFSET, plan.test)
        return
    from baxter2048.evaluate import executor

    yield from executor.map_in_order(functools.partial(renderer, plan), plan.total, workers=workers, backend=backend,
                                     address=address, window=2 * workers + 2)
