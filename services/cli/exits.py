"""The exit statuses of every `refplan` command (README: Commands)."""

EXIT_OK = 0
EXIT_FAILED = 1  # the system is not reachable, or the goal failed
EXIT_USAGE = 2  # bad arguments or input files
EXIT_INTERRUPTED = 130  # Ctrl-C: 128 + SIGINT
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for a tool killed by it
