"""``python -m jerkplan``: the same as the ``jerkplan`` command."""

from jerkplan.cli.app import main

main()
