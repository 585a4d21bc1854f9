"""doorbench: offline evaluation of vision-based door detection on labelled MCAP recordings."""

__version__ = "0.1.0"
