"""The three packages are well-formed ament_python packages that also install with pip."""
import configparser
from importlib.metadata import entry_points
import pathlib
import re

from catkin_pkg.package import parse_package
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ('pf_msgs_py', 'pf_ros', 'pf_sim_bridge')


@pytest.mark.parametrize('name', PACKAGES)
def test_package_xml_is_format_3_ament_python_with_valid_maintainer(name):
    pkg = parse_package(str(ROOT / name))  # raises on an invalid file or maintainer email
    assert pkg.name == name and pkg.package_format == 3
    assert pkg.get_build_type() == 'ament_python'
    assert re.fullmatch(r'[^@\s]+@[^@\s]+\.[a-z]+', pkg.maintainers[0].email)
    assert (ROOT / name / 'resource' / name).is_file()


@pytest.mark.parametrize('name', PACKAGES)
def test_setup_cfg_installs_scripts_where_ros2_run_looks(name):
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / name / 'setup.cfg')
    assert cfg['develop']['script_dir'] == f'$base/lib/{name}'
    assert cfg['install']['install_scripts'] == f'$base/lib/{name}'


@pytest.mark.parametrize('folder', PACKAGES + ('',))
def test_pytest_collects_what_colcon_test_and_a_bare_pytest_should(folder):
    """
    ``colcon test`` runs pytest in each package folder with no paths.

    Each package then collects its own lint tests only (their file names repeat across the
    packages), pf_sim_bridge also the suite, once; a bare pytest at the root the suite only.
    """
    import subprocess
    import sys
    flags = [] if folder else ['-P']  # the README's: the package folders must not shadow
    ini = configparser.ConfigParser()
    ini.read(ROOT / 'pytest.ini')  # its plugin blocks: this python lacks what ROS's need
    proc = subprocess.run([sys.executable, *flags, '-m', 'pytest', '--co', '-q', '-p',
                           'no:cacheprovider', *ini['pytest']['addopts'].split()],
                          cwd=ROOT / folder, capture_output=True, text=True, timeout=120)
    assert proc.returncode in (0, 5), proc.stdout[-2000:] + proc.stderr[-2000:]  # 5: none
    ids = [(line, line.split('::')[0].rsplit('/', 1)[-1])
           for line in proc.stdout.splitlines() if '::' in line]  # (test id, its file's name)
    suite_files = {f.name for f in (ROOT / 'tests').glob('test_*.py')}
    lint_files = {'test_copyright.py', 'test_flake8.py', 'test_pep257.py'}
    assert {file for _, file in ids} <= suite_files | lint_files
    suite = [i for i, file in ids if file in suite_files]
    if folder in ('pf_sim_bridge', ''):
        assert len(suite) == len(set(suite)) > 100
    else:
        assert not suite


def test_console_scripts_resolve_to_callables():
    wanted = {'learner', 'feedback', 'executor', 'pf-learner', 'pf-feedback', 'pf-executor',
              'pf-say'}
    scripts = {ep.name: ep for ep in entry_points(group='console_scripts') if ep.name in wanted}
    assert set(scripts) == wanted
    for ep in scripts.values():
        assert callable(ep.load()), ep


def test_package_data_loads_from_the_repository_root():
    """Run from a checkout, the package folders shadow the installs as namespace packages."""
    import subprocess
    import sys
    code = ('from pf_sim_bridge.humanoid.facts import NAO_H25; '
            'assert len(NAO_H25["joints"]) == 26')
    proc = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
