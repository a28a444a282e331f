"""The supervisor behind `refplan up`: stack files, readiness-gated start, restarts, ordered stop."""
