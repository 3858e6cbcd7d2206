"""icelab command line: the Typer app (main) and terminal tables (format), a thin shell over the library
(composition in icelab.composition).

`run` is the console script's entry point. It imports the app when called, so that a pool worker, which
multiprocessing's spawn starts by importing the parent's script, imports only this module (not Typer and the app).
One run (`icelab run EXPERIMENT [OVERRIDES] [--force] [-o DIR]`) takes the quick path of icelab.cli.quick,
without Typer; everything else goes to the app.
"""

import sys


def run() -> None:
    from icelab.cli.quick import quick_run

    quick_run(sys.argv[1:])  # exits when it flew the run
    from icelab.cli.main import app

    app()
