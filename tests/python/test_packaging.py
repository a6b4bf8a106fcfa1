"""What a wheel needs: one version, the package's data found where a wheel or a checkout has it."""

import pathlib
import re

import baxter2048
import pytest
from baxter2048 import _paths

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_one_version_the_installed_metadata_of_pyproject():
    pyproject = (REPO / "pyproject.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1)
    assert baxter2048.__version__ == version
    assert version not in (REPO / "python" / "baxter2048" / "__init__.py").read_text()  # no second copy
    assert 'license = { text = "MIT" }' in pyproject and "MIT License" in (REPO / "LICENSE").read_text()


def test_data_resolves_in_a_checkout():
    assert (_paths.urdf_dir() / "baxter_right_arm.urdf").is_file() and _paths.scene().is_file()
    assert (_paths.benchmarks_dir() / "bench_envs.py").is_file()
    assert _paths.font().is_file() and (_paths.assets_dir() / "dqn.pt").is_file()


def test_the_wheels_package_data_comes_first_and_a_missing_folder_names_both_places(tmp_path, monkeypatch):
    package, checkout = tmp_path / "site-packages" / "baxter2048", tmp_path / "checkout"
    (package / "urdf").mkdir(parents=True)
    (package / "urdf" / "baxter_right_arm.urdf").write_text("<robot/>")
    (checkout / "urdf").mkdir(parents=True)
    (checkout / "urdf" / "baxter_right_arm.urdf").write_text("<robot/>")
    monkeypatch.setattr(_paths, "PACKAGE", package)
    monkeypatch.setattr(_paths, "SOURCE_ROOT", checkout)
    assert _paths.urdf_dir() == package / "urdf"
    with pytest.raises(FileNotFoundError, match="benchmarks.*site-packages.*checkout"):
        _paths.benchmarks_dir()
