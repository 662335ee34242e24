# catkin_python_setup() installs the mend_ros module from src/; not for pip.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["mend_ros"], package_dir={"": "src"}))
