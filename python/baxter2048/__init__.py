"""baxter2048: a simulated Baxter robot that plays 2048 end to end.

Importing the package registers its Gymnasium ids, "baxter2048/Game2048-v0" and
"baxter2048/Baxter2048-v0" (`gymnasium.register_envs(baxter2048)` is the idiom that says so), and
imports nothing else of the project: the C++ core, the simulator and torch load when first used.
"""

from importlib import metadata as _metadata

from baxter2048.registration import register_envs as _register_envs

try:
    __version__ = _metadata.version("baxter2048")  # the one version: pyproject.toml's
except _metadata.PackageNotFoundError:  # the sources on sys.path without an install
    __version__ = "0+unknown"

_register_envs()
