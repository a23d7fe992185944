"""What `pip install .` ships: every data file the packages read at run time is in the wheel."""
import fnmatch
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("airfoil_model", "fmus", "orchestrator")
BUILT = {".so", ".dll", ".pyd", ".pyc"}          # compiled at install or build time, not shipped sources


def _package_data():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return config["tool"]["setuptools"]["package-data"]


def test_every_source_file_of_the_packages_is_package_data():
    """Each non-Python file in the packages (C sources, headers, scenarios) matches a package-data
    pattern, so an installed copy can compile the model core and build standalone FMUs as a
    checkout can."""
    data = _package_data()
    missing = []
    for package in PACKAGES:
        base = ROOT / package
        for path in base.rglob("*"):
            if not path.is_file() or path.suffix in BUILT | {".py"} or "__pycache__" in path.parts:
                continue
            rel = path.relative_to(base).as_posix()
            if not any(fnmatch.fnmatch(rel, pattern) for pattern in data.get(package, [])):
                missing.append(f"{package}/{rel}")
    assert not missing, f"not in [tool.setuptools.package-data]: {missing}"
