"""icelab command line: the Typer app (main) and terminal tables (format), a thin shell over the library
(composition in icelab.composition).

`run` is the console script's entry point. It imports the app when called, so that a pool worker, which
multiprocessing's spawn starts by importing the parent's script, imports only this module (not Typer and the app).
"""


def run() -> None:
    from icelab.cli.main import app

    app()
