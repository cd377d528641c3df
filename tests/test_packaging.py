"""A normal (non-editable) install ships every subpackage and every robot, and works from another folder."""

import os
import pathlib
import subprocess
import sys
import tomllib

import pytest

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


ROOT = pathlib.Path(__file__).resolve().parent.parent


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "mjxgait").rglob("__init__.py")}
    assert found | {"mjxgait.models"} == listed


@pytest.mark.slow
def test_wheel_install_loads_every_robot_from_another_folder(tmp_path):
    wheels, target = tmp_path / "wheels", tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                    str(wheels), str(ROOT)], check=True, capture_output=True)
    (wheel,) = wheels.glob("mjxgait-*.whl")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    code = ("import mjxgait, pathlib; from mjxgait import robots; "
            "assert 'site' in pathlib.Path(mjxgait.__file__).parts, mjxgait.__file__; "
            "names = robots.available(); [robots.load(n) for n in names]; "
            "mjxgait.experiments.get('rong2009'); print(','.join(names))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(target)
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    shipped = set(out.stdout.strip().split(","))
    assert shipped == {p.stem for p in (ROOT / "models").glob("*.xml")}
