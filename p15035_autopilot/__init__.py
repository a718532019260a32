"""P15035 lateral autopilot: discrete sliding-mode control of a two-elevon flying wing."""

__version__ = '0.1.0'
