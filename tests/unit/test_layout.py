"""The folders say the architecture: beside the package's entry (``cli``) and its shared vocabulary
(``types``) every module sits in the sub-package of its stage or shell (docs/architecture.md)."""

import os

import overt_attention

STAGE_PACKAGES = {"settings", "perception", "control", "modes", "attention", "saliency", "motion",
                  "explanation", "evaluation", "runtime", "sim", "ros", "naoqi"}


def _package_dir() -> str:
    return os.path.dirname(overt_attention.__file__)


def test_only_the_entry_and_the_vocabulary_sit_at_the_top():
    flat = sorted(name[:-3] for name in os.listdir(_package_dir()) if name.endswith(".py"))
    assert flat == ["__init__", "cli", "types"]


def test_every_sub_package_is_a_known_stage_or_shell_with_a_docstring():
    found = set()
    for name in os.listdir(_package_dir()):
        init = os.path.join(_package_dir(), name, "__init__.py")
        if os.path.isfile(init):
            found.add(name)
            with open(init, encoding="utf-8") as handle:
                assert handle.read().lstrip().startswith('"""'), f"{name}/__init__.py says what the package is for"
    assert found == STAGE_PACKAGES
