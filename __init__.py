"""Not a module of icelab: the clone's own folder. Python run in the folder above a clone named ``icelab``
finds this folder first when it imports ``icelab``; without this file it would be an empty namespace package
(``icelab.compose``: AttributeError). So the real package, ``icelab/icelab``, is loaded in its place."""

import importlib.util
import sys
from pathlib import Path

if __name__ == "icelab":  # imported under any other name (a tool scanning the folder): nothing to do
    _inner = Path(__file__).resolve().parent / "icelab" / "__init__.py"
    if not _inner.is_file():
        raise ImportError(f"{Path(__file__).parent} is an icelab clone without its icelab/ package: cd into it")
    _spec = importlib.util.spec_from_file_location("icelab", _inner, submodule_search_locations=[str(_inner.parent)])
    _module = importlib.util.module_from_spec(_spec)
    sys.modules["icelab"] = _module  # the import statement returns what sys.modules holds after this file ran
    _spec.loader.exec_module(_module)
