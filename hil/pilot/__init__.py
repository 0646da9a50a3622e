"""The pilot in the loop: stick sources (inputs.py), the flight-control modes (modes.py), the pilot
as the HIL loop's controller (link.py) and each pass's debrief (debrief.py)."""
