"""The interfaces people use: a terminal UI (`refplan tui`) and a web GUI (`refplan ui`)
over the goals and executor services.

They have no logic of their own: `model.LiveModel` holds what the bus said (the menu,
the goal's plans and step status, kb changes in words, camera frames and detections,
notices), `live.LiveSession` feeds it and turns the user's choices into requests, and
`tui` and `web` draw it.
"""
