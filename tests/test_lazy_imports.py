"""``import toytree.recipes`` (what ``mujoco_exp`` needs) loads no learner; the public names of
``toytree`` still import from the package; the notebook's readers of committed results load
neither torch nor gymnasium, and the toy's never loads ``mujoco_exp``."""

import subprocess
import sys

HEAVY = ("toytree.learner", "toytree.runs", "toytree.experiments", "toytree.config")


def loaded_after(statement: str, prefixes: tuple[str, ...] = ("toytree",)) -> set[str]:
    code = (
        f"{statement}; import sys; "
        f"print(' '.join(m for m in sys.modules if m.split('.')[0] in {prefixes!r}))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    return set(done.stdout.split())


def test_recipes_load_alone():
    loaded = loaded_after("import toytree.recipes")
    assert loaded == {"toytree", "toytree.recipes"}, loaded
    assert not loaded & set(HEAVY)


def test_public_names_still_import():
    import toytree

    loaded = loaded_after("from toytree import ToyConfig, learning_curves, recipes, TreeMDP")
    assert {"toytree.learner", "toytree.runs", "toytree.recipes"} <= loaded
    assert set(toytree.__all__) == set(toytree._HOMES)
    for name in toytree.__all__:
        assert getattr(toytree, name) is not None
    assert "ToyConfig" in dir(toytree)


def test_the_readers_of_committed_results_stay_light():
    heavy = ("torch", "gymnasium", "mujoco_exp")
    assert not loaded_after("import toytree.reproduction", heavy) & {"torch", "mujoco_exp"}
    loaded = loaded_after("import mujoco_exp.studies", heavy)
    assert loaded == {"mujoco_exp", "mujoco_exp.studies"}, loaded
