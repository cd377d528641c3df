"""scripts/gpu/: the wheels bundled and cut into parts (prepare.py), carried over several calls, checked,
reassembled and installed by the entry script, which then runs its named steps and writes every
result as it goes (entry.py). Run on the CPU with tiny wheels and tiny steps in temporary folders."""

import base64
import hashlib
import importlib.util
import json
import pathlib
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _module(name):
    spec = importlib.util.spec_from_file_location(f"gpu_{name}", ROOT / "scripts" / "gpu" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


prepare = _module("prepare")
entry = _module("entry")


def _wheel(folder: pathlib.Path, name: str, value: int) -> pathlib.Path:
    """A minimal pure-Python wheel of package ``name`` whose ``VALUE`` is ``value``."""
    files = {f"{name}/__init__.py": f"VALUE = {value}\n" + "# padding\n" * 200,
             f"{name}-1.0.dist-info/METADATA": f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n",
             f"{name}-1.0.dist-info/WHEEL": "Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\nTag: py3-none-any\n"}
    record = []
    for path, text in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(text.encode()).digest()).rstrip(b"=").decode()
        record.append(f"{path},sha256={digest},{len(text.encode())}")
    record.append(f"{name}-1.0.dist-info/RECORD,,")
    files[f"{name}-1.0.dist-info/RECORD"] = "\n".join(record) + "\n"
    path = folder / f"{name}-1.0-py3-none-any.whl"
    with zipfile.ZipFile(path, "w") as z:
        for p, text in files.items():
            z.writestr(p, text)
    return path


def _entry(dest: pathlib.Path, *args) -> subprocess.CompletedProcess:
    """The staged copy of the entry script (it runs from the code it was staged with)."""
    return subprocess.run([sys.executable, str(dest / "src" / "scripts" / "gpu" / "entry.py"), *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_parts_carried_over_three_calls_are_checked_then_installed(tmp_path):
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _wheel(wheels, "gpu_entry_fake_a", 1)
    _wheel(wheels, "gpu_entry_fake_b", 2)
    parts = tmp_path / "parts"
    manifest = prepare.split(wheels, parts, part_mb=0.001)  # 1 000-byte parts
    n = len(manifest["parts"])
    assert n >= 3 and all(p["size"] <= 1000 for p in manifest["parts"])
    assert sum(p["size"] for p in manifest["parts"]) == manifest["bundle"]["size"]
    stage, out = tmp_path / "stage", tmp_path / "out"

    # call 1: the first part only -> collected, nothing installed, the missing parts named (exit 3)
    call1 = tmp_path / "call1"
    prepare.stage(call1, parts, which=[0])
    r = _entry(call1, "--parts", call1 / "parts", "--stage", stage, "--out", out)
    assert r.returncode == 3, r.stdout + r.stderr
    state = json.loads((out / "entry.json").read_text())["phases"]["collect"]
    assert state["copied"] == ["bundle.part00"] and len(state["missing"]) == n - 1

    # call 2: the rest, one of them corrupted -> refused by name, still waiting for it
    call2 = tmp_path / "call2"
    prepare.stage(call2, parts, which=list(range(1, n)))
    bad = call2 / "parts" / "bundle.part01"
    bad.write_bytes(b"x" + bad.read_bytes()[1:])
    r = _entry(call2, "--parts", call2 / "parts", "--stage", stage, "--out", out)
    assert r.returncode == 3
    state = json.loads((out / "entry.json").read_text())["phases"]["collect"]
    assert state["refused"] == ["bundle.part01"] and state["missing"] == ["bundle.part01"]

    # call 3: the good part -> reassembled, checked, installed (no steps: the slow test runs them)
    call3 = tmp_path / "call3"
    prepare.stage(call3, parts, which=[1])
    r = _entry(call3, "--parts", call3 / "parts", "--stage", stage, "--out", out, "--steps", "", "--deadline", 200)
    assert r.returncode == 0, r.stdout + r.stderr
    rec = json.loads((out / "entry.json").read_text())
    assert rec["phases"]["install"]["installed"] == sorted(manifest["wheels"])
    site = stage / "site"
    assert (site / "gpu_entry_fake_a" / "__init__.py").read_text().startswith("VALUE = 1")
    assert (site / "gpu_entry_fake_b" / "__init__.py").read_text().startswith("VALUE = 2")
    assert rec["warp_kernel_cache"] == str(stage / "warp-kernels")

    # a fourth call installs nothing again
    r = _entry(call3, "--parts", call3 / "parts", "--stage", stage, "--out", out, "--steps", "")
    assert r.returncode == 0 and json.loads((out / "entry.json").read_text())["phases"]["install"]["installed"] == "already"


def test_a_bundle_that_does_not_match_its_checksum_is_not_installed(tmp_path):
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _wheel(wheels, "gpu_entry_fake_c", 3)
    parts = tmp_path / "parts"
    prepare.split(wheels, parts, part_mb=0.001)
    stage = tmp_path / "stage"
    entry.collect(parts, stage)
    manifest = json.loads((stage / "manifest.json").read_text())
    manifest["bundle"]["sha256"] = "0" * 64
    (stage / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(SystemExit, match="bundle does not match"):
        entry.install(stage, tmp_path / "site")
    assert not (tmp_path / "site" / "gpu_entry_fake_c").exists()


def test_the_bench_plan_puts_every_robots_raw_pair_first():
    plan = entry.bench_plan(["a", "b"], [4096, 32768], entry.BENCH_BACKENDS)
    assert plan[:6] == [("a", 4096, "warp_raw"), ("a", 4096, "mjx_raw"), ("a", 4096, "agreement"),
                        ("b", 4096, "warp_raw"), ("b", 4096, "mjx_raw"), ("b", 4096, "agreement")]
    assert plan[6:8] == [("a", 4096, "warp_loop"), ("a", 4096, "loop")]
    assert len(plan) == 2 * 2 * 6 + 2 and plan[-1] == ("b", 32768, "mjx_rollout")


def test_the_warp_table_gives_ratios_agreement_and_invalid_fractions():
    rows = [{"robot": "aibo_ers7", "batch": 4096, "backend": "mjx_raw", "steps_per_s": 1e6, "device": "H"},
            {"robot": "aibo_ers7", "batch": 4096, "backend": "warp_raw", "steps_per_s": 3e6, "invalid_fraction": 0.25,
             "device": "H"},
            {"robot": "aibo_ers7", "batch": 4096, "backend": "loop", "steps_per_s": 2e6, "compile_s": 40.0},
            {"robot": "aibo_ers7", "batch": 4096, "backend": "warp_loop", "skipped": "timeout"},
            {"robot": "aibo_ers7", "batch": None, "backend": "agreement", "max_abs_joint_rad": 1e-4,
             "max_abs_torso_m": 2e-5}]
    table = entry.warp_table(rows)
    line = [ln for ln in table.splitlines() if ln.startswith("| `aibo_ers7`")][0]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[2:5] == ["1 M", "3 M (25% invalid)", "3.00"]
    assert cells[8:11] == ["2 M", "skipped", "–"]
    assert cells[11] == "40 s / –" and cells[12] == "1.0e-04 rad, 2.0e-05 m"


@pytest.mark.slow
def test_the_entry_runs_bench_and_pso_steps_on_the_cpu(tmp_path):
    """The whole path of a GPU call without the install: devices, a tiny bench (MJX-JAX and MuJoCo
    Warp raw rows, the agreement row), pso; every result file written."""
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "gpu" / "entry.py"), "--no-install", "--stage",
                        str(tmp_path / "stage"), "--out", str(out), "--steps", "devices,bench,pso", "--tiny",
                        "--robots", "aibo_ers7", "--batches", "2", "--backends", "warp_raw,mjx_raw",
                        "--duration", "0.04", "--deadline", "800"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    rows = json.loads((out / "bench.json").read_text())
    by = {row["backend"]: row for row in rows}
    assert set(by) == {"warp_raw", "mjx_raw", "agreement"}
    assert by["mjx_raw"]["steps_per_s"] > 0 and by["warp_raw"]["steps_per_s"] > 0
    assert by["agreement"]["finite"] and by["agreement"]["max_abs_joint_rad"] < 1e-2
    assert "| `aibo_ers7` | 2 |" in (out / "bench.md").read_text()
    assert json.loads((out / "pso.json").read_text())
    devices = json.loads((out / "devices.json").read_text())
    assert devices["default_backend"] == "cpu" and devices["devices"] and devices["mujoco_mjx"] == "importable"
    rec = json.loads((out / "entry.json").read_text())
    assert all(s["result"]["rc"] == 0 for s in rec["steps"].values())
