"""Prepare a GPU machine's packages on the development machine: download the pinned wheels, bundle
them, cut the bundle into parts that each fit one transfer, and stage the code beside them.

    python scripts/gpu/prepare.py download [--wheels .wheels]
    python scripts/gpu/prepare.py split [--wheels .wheels] [--parts .wheels/parts] [--part-mb 50]
    python scripts/gpu/prepare.py stage DEST [--parts .wheels/parts] [--part K ...] [--results DIR]

``download`` fetches the cp312 manylinux wheels of :data:`PINNED` (the project's pins: mujoco,
mujoco-mjx, warp-lang, and the small pure-Python needs a GPU image without MuJoCo lacks) with
``pip download --no-deps`` into the ignored ``.wheels/``. ``split`` packs every wheel of that folder
into one uncompressed tar (the bundle: the 149 MB warp-lang wheel and the rest) and cuts it into
byte parts ``bundle.partNN`` of at most ``--part-mb`` MB, with ``manifest.json``: each part's and each
wheel's size and SHA-256 and the whole bundle's. ``stage DEST`` copies what one transfer carries into
DEST (emptied first): the code (``mjxgait/``, ``models/``, ``scripts/``, ``pyproject.toml``) under
``DEST/src``, the manifest and the parts named by ``--part`` (all when none) under ``DEST/parts``, and
optionally earlier results (``--results``, read by the entry script as rows already done).

On the GPU machine ``scripts/gpu/entry.py`` collects the parts of each transfer into a staging
folder, and once all have arrived checks them, reassembles the bundle and installs the wheels.
Standard library only.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import pathlib
import shutil
import subprocess
import sys
import tarfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: the wheels a GPU image with JAX but without MuJoCo needs (pyproject.toml's pins; small pure-Python
#: needs of mujoco / mujoco-mjx absent there: trimesh, glfw, pyopengl, websockets; evosax and dotmap for
#: scripts/bench_pso_overhead.py's evosax row)
PINNED = ("mujoco==3.17.0", "mujoco-mjx==3.17.0", "warp-lang==1.18.0", "trimesh==5.2.5", "glfw==2.11.1",
          "pyopengl==4.0.0", "websockets==17.4", "evosax==0.3.2", "dotmap==1.3.30")
PLATFORMS = ("manylinux_2_28_x86_64", "manylinux_2_27_x86_64", "manylinux_2_17_x86_64", "manylinux2014_x86_64",
             "manylinux1_x86_64")
MANIFEST = "manifest.json"
CODE = ("mjxgait", "models", "scripts", "pyproject.toml")
MB = 1_000_000


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def download(wheels: pathlib.Path, pins=PINNED, python_version: str = "3.12") -> list[pathlib.Path]:
    """``pip download --no-deps`` of ``pins`` as CPython ``python_version`` manylinux x86-64 wheels."""
    wheels.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--only-binary=:all:", "--python-version",
           python_version, "--implementation", "cp", "-d", str(wheels)]
    for p in PLATFORMS:
        cmd += ["--platform", p]
    subprocess.run(cmd + list(pins), check=True)
    return sorted(wheels.glob("*.whl"))


def bundle(wheel_files) -> tuple[bytes, dict]:
    """(one uncompressed tar of the wheels, {wheel name: {size, sha256}})."""
    buf, wheels = io.BytesIO(), {}
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.PAX_FORMAT) as tar:
        for path in sorted(wheel_files, key=lambda p: p.name):
            data = path.read_bytes()
            info = tarfile.TarInfo(path.name)
            info.size, info.mode, info.mtime = len(data), 0o644, 0
            tar.addfile(info, io.BytesIO(data))
            wheels[path.name] = {"size": len(data), "sha256": sha256(data)}
    return buf.getvalue(), wheels


def split(wheels: pathlib.Path, parts: pathlib.Path, part_mb: float = 50.0) -> dict:
    """Cut the bundle of ``wheels/*.whl`` into ``parts/bundle.partNN`` (at most ``part_mb`` MB each) and
    write ``parts/manifest.json``; returns the manifest."""
    files = sorted(wheels.glob("*.whl"))
    if not files:
        raise SystemExit(f"no wheels in {wheels} (run: python scripts/gpu/prepare.py download)")
    if not part_mb > 0:
        raise SystemExit(f"--part-mb must be positive, got {part_mb}")
    data, wheel_info = bundle(files)
    size = max(int(part_mb * MB), 1)
    if parts.exists():
        shutil.rmtree(parts)
    parts.mkdir(parents=True)
    manifest = {"bundle": {"size": len(data), "sha256": sha256(data)}, "wheels": wheel_info, "parts": []}
    for k, start in enumerate(range(0, len(data), size)):
        piece = data[start:start + size]
        name = f"bundle.part{k:02d}"
        (parts / name).write_bytes(piece)
        manifest["parts"].append({"name": name, "size": len(piece), "sha256": sha256(piece)})
    (parts / MANIFEST).write_text(json.dumps(manifest, indent=1))
    return manifest


def stage(dest: pathlib.Path, parts: pathlib.Path, which=None, results: pathlib.Path | None = None,
          root: pathlib.Path = ROOT) -> list[str]:
    """Fill ``dest`` (emptied first) with one transfer's load: the code under ``dest/src``, the manifest
    and the parts ``which`` (indices; None: all) under ``dest/parts``, ``results`` under
    ``dest/results``. Returns the part names staged."""
    manifest = json.loads((parts / MANIFEST).read_text())
    names = [p["name"] for p in manifest["parts"]]
    chosen = names if which is None else [names[k] for k in which]
    if dest.exists():
        shutil.rmtree(dest)
    (dest / "parts").mkdir(parents=True)
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", "results", ".ipynb_checkpoints")
    for item in CODE:
        src = root / item
        if src.is_dir():
            shutil.copytree(src, dest / "src" / item, ignore=skip)
        else:
            (dest / "src").mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / "src" / item)
    shutil.copy2(parts / MANIFEST, dest / "parts" / MANIFEST)
    for name in chosen:
        shutil.copy2(parts / name, dest / "parts" / name)
    if results is not None and results.is_dir():
        shutil.copytree(results, dest / "results", ignore=skip)
    return chosen


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("download", help="pip download the pinned wheels")
    d.add_argument("--wheels", type=pathlib.Path, default=ROOT / ".wheels")
    s = sub.add_parser("split", help="bundle the wheels and cut the bundle into parts")
    s.add_argument("--wheels", type=pathlib.Path, default=ROOT / ".wheels")
    s.add_argument("--parts", type=pathlib.Path, default=None, help="default: WHEELS/parts")
    s.add_argument("--part-mb", type=float, default=50.0, help="largest part, MB (a transfer carries 64 MiB in all)")
    g = sub.add_parser("stage", help="copy one transfer's load (code, manifest, some parts) into DEST")
    g.add_argument("dest", type=pathlib.Path)
    g.add_argument("--parts", type=pathlib.Path, default=ROOT / ".wheels" / "parts")
    g.add_argument("--part", type=int, action="append", default=None, help="part index to include (repeatable)")
    g.add_argument("--results", type=pathlib.Path, default=None, help="earlier results to carry (rows done)")
    a = ap.parse_args(argv)
    if a.cmd == "download":
        for w in download(a.wheels):
            print(w.name, w.stat().st_size)
    elif a.cmd == "split":
        m = split(a.wheels, a.parts or a.wheels / "parts", a.part_mb)
        print(f"bundle of {len(m['wheels'])} wheels, {m['bundle']['size'] / MB:.1f} MB, sha256 "
              f"{m['bundle']['sha256'][:16]}...: " + ", ".join(f"{p['name']} {p['size'] / MB:.1f} MB" for p in m["parts"]))
    else:
        names = stage(a.dest, a.parts, a.part, a.results)
        print(f"staged code and {names or 'no parts'} in {a.dest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
