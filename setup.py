"""For catkin only (``catkin_python_setup()`` reads the package layout from here); pip uses pyproject.toml.

The version is package.xml's, which catkin requires here; pyproject.toml states the same one.
"""

import re
from pathlib import Path

from setuptools import find_packages, setup

_VERSION = re.search(r"<version>([^<]+)</version>", (Path(__file__).resolve().parent / "package.xml").read_text()).group(1)

setup(version=_VERSION, packages=find_packages("src"), package_dir={"": "src"})
