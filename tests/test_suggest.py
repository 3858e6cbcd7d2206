"""'Did you mean': keys, their last parts, and config groups (controler=adp -> controller=)."""

from icelab.suggest import close_matches, did_you_mean

KEYS = ["controller.name", "controller.adp.R", "controller.adp.Q", "controller.adp.delta_bar", "sensors.kind"]
KEYS += ["sim.seed", "seed", "delta_bar"]
GROUPS = ["controller", "sensors", "sim", "faults"]


def test_a_typo_of_a_group_names_the_group_form_first():
    assert close_matches("controler", KEYS, groups=GROUPS)[0] == "controller="
    assert did_you_mean("sensor", KEYS, groups=GROUPS).startswith(" (did you mean sensors=, sensors.kind")


def test_a_key_closer_than_any_group_keeps_its_place():
    assert close_matches("seeds", KEYS, groups=GROUPS) == ["seed", "sim.seed"]
    assert "controller=" not in close_matches("controller.adp.delta_barr", KEYS, groups=GROUPS)


def test_without_groups_only_keys_are_suggested():
    assert "controller=" not in close_matches("controler", KEYS)
    assert did_you_mean("nothing_like_it", KEYS, groups=GROUPS) == ""
