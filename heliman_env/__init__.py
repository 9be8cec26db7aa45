"""HeliMan-Gym: shipboard helicopter deck-handling simulator and Gymnasium benchmark."""

__version__ = "0.1.0"
