"""cmake --install puts the package where Debian's python3 finds it, and the installed copy imports."""

import os
import subprocess
import sys

import pytest

BUILD = os.environ.get("SWITCHDYN_BUILD_DIR", "")
INSTALL_DIR = os.environ.get("SWITCHDYN_PYTHON_INSTALL_DIR", "")
CMAKE = os.environ.get("CMAKE_COMMAND", "cmake")


def test_install_into_a_prefix_and_import(tmp_path):
    if not BUILD or not INSTALL_DIR:
        pytest.skip("run by CTest (SWITCHDYN_BUILD_DIR, SWITCHDYN_PYTHON_INSTALL_DIR)")
    prefix = tmp_path / "prefix"
    subprocess.run([CMAKE, "--install", BUILD, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / INSTALL_DIR
    assert (site / "switchdyn" / "__init__.py").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = "import switchdyn, sys; m = switchdyn.fit([switchdyn.simulate_pendulum(frames=60)], max_rounds=2); print(switchdyn.__file__)"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().startswith(str(site))


def test_default_install_dir_is_on_pythons_path():
    if not INSTALL_DIR:
        pytest.skip("run by CTest (SWITCHDYN_PYTHON_INSTALL_DIR)")
    if os.path.isabs(INSTALL_DIR):
        pytest.skip("an absolute install dir was configured")
    # With the default prefix (/usr/local) or Debian's own (/usr) the package lands on sys.path.
    prefix = "/usr" if INSTALL_DIR == "lib/python3/dist-packages" else "/usr/local"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([sys.executable, "-c", "import sys; print('\\n'.join(sys.path))"], capture_output=True, text=True,
                       env=env)
    assert os.path.join(prefix, INSTALL_DIR) in p.stdout.split("\n")
