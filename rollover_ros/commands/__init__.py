"""One module per ``rollover`` subcommand; each has ``add_parser(subparsers)``.

``add_parser`` sets ``run`` on the parsed namespace: a function of the namespace returning the
exit status.
"""
