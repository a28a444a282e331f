"""The `refplan` command, one module per subcommand (see main.py)."""
