"""Plumbing every service shares: the typed bus (Zenoh, in memory), codec, configs, lifecycle."""
