"""For catkin only (``catkin_python_setup()`` reads the package layout from here); pip uses pyproject.toml."""

from setuptools import find_packages, setup

setup(packages=find_packages("src"), package_dir={"": "src"})
