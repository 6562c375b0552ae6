"""The command line: typer commands that hand off to plain functions, errors shown at this edge."""
