"""dobadrc: disturbance-observer-based ADRC design, analysis and simulation."""

__version__ = "0.1.0"
