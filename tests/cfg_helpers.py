"""Build a Config in tests: `make_cfg(controller, duration_s, **{"dotted.key": value})`."""

from icelab.config import Config


def make_cfg(controller: str = "adp", duration_s: float = 2.0, **over) -> Config:
    cfg = Config()
    cfg.controller.name = controller
    cfg.sim.duration_s = duration_s
    for key, value in over.items():
        obj = cfg
        *path, leaf = key.split(".")
        for p in path:
            obj = getattr(obj, p)
        setattr(obj, leaf, value)
    return cfg
