"""The rerun view: the deck scene and the blueprint (scene.py), a run's time histories turned into
view tracks (tracks.py), the recording and its sinks (recording.py), and the live recorder of the
HIL loop (live.py).

View frame: the landing-area frame turned right-handed z up -- x along the landing axis from the
ramp, y to port, z up from the deck [m] -- so the deck lies still under the aircraft."""
