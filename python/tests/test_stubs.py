"""The type stubs say what the native module has: mypy's stubtest compares
every name, signature and class of `mend._mend` with `_mend.pyi`."""

import subprocess
import sys

import pytest


def test_the_stubs_match_the_module():
    pytest.importorskip("mypy", reason="mypy is not installed (.ci/python-tests installs it)")
    out = subprocess.run([sys.executable, "-m", "mypy.stubtest", "mend"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr


def test_every_public_name_has_a_docstring():
    import inspect

    import mend

    missing = []
    for name in mend.__all__:
        if name.startswith("__"):
            continue
        obj = getattr(mend, name)
        if not obj.__doc__:
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            missing += [f"{name}.{k}" for k, v in vars(obj).items() if not k.startswith("_") and not v.__doc__]
    assert missing == [], f"no docstring: {missing}"
