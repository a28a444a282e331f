"""Decision replay of recorded runs."""
