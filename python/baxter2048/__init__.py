"""baxter2048: a simulated Baxter robot that plays 2048 end to end."""

__version__ = "0.1.0"
