"""An installed (non-editable) copy works on its own: the domain schema validates, the deployment profiles
and the router config are found from any directory, every third-party import is a declared dependency,
and `vta deploy init --systemd` writes units that systemd accepts and that start the real processes."""
from __future__ import annotations

import ast
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
import zipfile
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tests.conftest import ROOT, free_port, run_vta, terminate, wait_port


def _declared() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return {canonicalize_name(Requirement(r).name) for r in project["dependencies"]}


def test_every_third_party_import_is_a_declared_dependency():
    dists = packages_distributions()
    imported: dict[str, str] = {}
    for path in (ROOT / "vta_runtime").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module] if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
                     else [])
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "vta_runtime" and top != "__future__":
                    imported.setdefault(top, str(path.relative_to(ROOT)))
    declared = _declared()
    undeclared = {mod: where for mod, where in imported.items()
                  if not any(canonicalize_name(d) in declared for d in dists.get(mod, [mod]))}
    assert not undeclared, f"imported but not in [project] dependencies: {undeclared}"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A wheel built from the sources, installed (non-editable) into a folder of its own."""
    tmp = tmp_path_factory.mktemp("installed")
    src = tmp / "src"
    src.mkdir()
    for f in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / f, src / f)
    shutil.copytree(ROOT / "vta_runtime", src / "vta_runtime", ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp / "dist"), str(src)],
                   check=True, capture_output=True, timeout=600)
    wheel = next((tmp / "dist").glob("vta_runtime-*.whl"))
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    for f in ("vta_runtime/understanding/domain.schema.json", "vta_runtime/deploy/local.toml",
              "vta_runtime/deploy/secure.toml", "vta_runtime/deploy/zenoh-router.json5",
              "vta_runtime/understanding/domains/home_robot.yaml"):
        assert f in names, f"{f} is not in the wheel"
    requires = {canonicalize_name(Requirement(x.split(":", 1)[1].strip()).name)
                for x in meta.splitlines() if x.startswith("Requires-Dist:") and "extra ==" not in x}
    assert {"jsonschema", "pillow", "tqdm"} <= requires
    target = tmp / "site"
    subprocess.run([*pip, "install", "--no-deps", "--target", str(target), str(wheel)], check=True,
                   capture_output=True, timeout=600)
    return target


def _run_installed(target: Path, cwd: Path, *argv: str, **kw) -> subprocess.CompletedProcess:
    # the installed copy first on the path; its dependencies come from this environment
    env = dict(os.environ, PYTHONPATH=str(target), PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, *argv], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=kw.pop("timeout", 120), **kw)


def test_an_installed_copy_validates_domains_and_finds_its_profiles_from_any_directory(installed, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nslot_types: {}\nintents: {}\nintnets: {}\n")
    p = _run_installed(installed, tmp_path, "-c", f"""
import vta_runtime, sys
assert vta_runtime.__file__.startswith({str(installed)!r}), vta_runtime.__file__
from vta_runtime.understanding import load_domain, DomainError
load_domain("home_robot")
try:
    load_domain({str(bad)!r})
except DomainError as e:
    print("refused:", e)
""")
    assert p.returncode == 0, p.stderr
    assert "refused:" in p.stdout and "intnets" in p.stdout  # the schema was found and applied
    p = _run_installed(installed, tmp_path, "-m", "vta_runtime.cli", "deploy", "init", "--systemd", "units",
                       "--profile", "local")
    assert p.returncode == 0, p.stderr
    asr = (tmp_path / "units" / "vta-asr.service").read_text()
    assert f"--config {installed}/vta_runtime/deploy/local.toml" in asr
    p = _run_installed(installed, tmp_path, "-c", "from vta_runtime.router import DEFAULT_CONFIG as c; "
                       "assert c.is_file(), c; print(c)")
    assert p.returncode == 0 and p.stdout.startswith(str(installed)), p.stderr


def _exec_start(unit: str) -> tuple[list[str], dict[str, str], str]:
    """(argv, environment, working directory) of a unit, as systemd would run it."""
    argv = shlex.split(re.search(r"^ExecStart=(.*)$", unit, re.M).group(1).replace("%%", "%").replace("$$", "$"))
    env = dict(shlex.split(v)[0].split("=", 1) for v in re.findall(r"^Environment=(.*)$", unit, re.M))
    return argv, env, re.search(r"^WorkingDirectory=(.*)$", unit, re.M).group(1).replace("%%", "%")


def test_systemd_units_one_per_actor_plus_the_router_that_systemd_accepts_and_that_run(tmp_path):
    port = free_port()
    dep = tmp_path / "robot.toml"
    dep.write_text(f'robot = "r7"\n[router]\nendpoint = "tcp/127.0.0.1:{port}"\n[up]\nactors = ["humanoid", "intent"]\n'
                   'restart_backoff_s = [1.5, 3]\nrestart_limit_burst = 4\n')
    work = tmp_path / "work dir"  # a space: the units quote it
    work.mkdir()
    p = run_vta("deploy", "init", "--systemd", str(tmp_path / "units"), "--file", str(dep), "--workdir", str(work))
    assert p.returncode == 0, p.stderr
    units = {f.name: f.read_text() for f in (tmp_path / "units").iterdir()}
    assert sorted(units) == ["vta-humanoid.service", "vta-intent.service", "vta-router.service", "vta.target"]
    for name in ("vta-humanoid.service", "vta-intent.service", "vta-router.service"):
        u = units[name]
        for line in ("Restart=on-failure", "RestartPreventExitStatus=2", "RestartSec=1.5", "StartLimitBurst=4",
                     "StartLimitIntervalSec=60", "WantedBy=vta.target"):
            assert line in u.splitlines(), (name, line)
    assert "After=network-online.target vta-router.service" in units["vta-intent.service"]
    assert "Wants=vta-router.service vta-humanoid.service vta-intent.service" in units["vta.target"]
    if shutil.which("systemd-analyze"):
        check = subprocess.run(["systemd-analyze", "verify", "--man=no", *sorted((tmp_path / "units").iterdir())],
                               capture_output=True, text=True, timeout=120)
        assert check.returncode == 0 and not check.stderr.strip(), check.stderr
    # what systemd would start is the real thing: the router, then an actor that joins it
    procs = []
    try:
        for name in ("vta-router.service", "vta-intent.service"):
            argv, env, cwd = _exec_start(units[name])
            assert cwd == str(work)
            procs.append(subprocess.Popen(argv, cwd=cwd, env=dict(os.environ, **env), stdout=subprocess.PIPE,
                                          stderr=subprocess.STDOUT, text=True))
            if name == "vta-router.service":
                wait_port(port, 30)
        line = ""
        for line in procs[1].stdout:
            if "running" in line or "error" in line:
                break
        assert line.strip() == "actor intent running on robot r7", line
    finally:
        for proc in procs:
            terminate(proc)
