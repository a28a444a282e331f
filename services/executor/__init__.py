"""The executor service: plans goals, dispatches skills, monitors the world, replans."""
