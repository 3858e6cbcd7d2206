"""icelab command line: Typer app (main), config composition (compose), terminal tables (format)."""
