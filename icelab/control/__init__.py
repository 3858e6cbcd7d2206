"""Controllers: one interface (icelab.control.base), one module each."""
