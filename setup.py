"""Build hook: compiles the C99 core and the simulator kernel into cffi extensions.

Everything else about the package lives in pyproject.toml.
"""

from setuptools import setup

setup(
    cffi_modules=[
        "src/cfql/_build_core.py:ffibuilder",
        "src/cfql/sim/_build_kernel.py:ffibuilder",
    ],
)
