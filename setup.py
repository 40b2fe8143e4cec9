# The Python package drone_racing (python/drone_racing) for catkin_python_setup(): catkin joins it with the
# generated drone_racing.msg in the devel and install spaces. Not for pip: the compiled drone_racing.core
# comes from the CMake build (scripts/build.sh).
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["drone_racing"], package_dir={"": "python"}))
