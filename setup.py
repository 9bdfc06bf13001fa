"""The one build fact pyproject.toml cannot state: the list of packages.

Every package under ``bikecore/`` is found (its data folders too, as
namespace packages, so that their files are package data of their own
folder), and ``generated/``, which ``make derive`` writes, is added as
``bikecore.generated`` (``[tool.setuptools.package-dir]`` names its
folder). ``benchmarks/`` and ``docs/``, beside ``bikecore/``, are not
packages of the wheel. Everything else about the build is in pyproject.toml.
"""

from setuptools import find_namespace_packages, setup

setup(packages=[*find_namespace_packages(include=["bikecore", "bikecore.*"],
                                         exclude=["*.__pycache__"]),
                "bikecore.generated"])
