"""Each package.xml depends on exactly what its package's code imports, and the ament toolchain.

Imports are read with ``ast`` from every module of the package (and its launch files); the ROS
message packages the rclpy backend loads by name (``rosidl_runtime_py.get_message``) count as
imports of pf_ros. Python modules map to their rosdep keys; modules without a rosdep key are
listed with the reason.
"""
import ast
import pathlib
import sys

from catkin_pkg.package import parse_package
import pytest

from pf_ros.runtime.port import MESSAGE_TYPES

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ('pf_msgs_py', 'pf_ros', 'pf_sim_bridge')
#: Python module -> rosdep key
ROSDEP = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'PIL': 'python3-pil',
          'matplotlib': 'python3-matplotlib', 'pybullet': 'python3-pybullet-pip',
          'pybullet_data': 'python3-pybullet-pip', 'scipy': 'python3-scipy',
          'tqdm': 'python3-tqdm'}
#: modules with no rosdep key, and why
NO_KEY = {'cyclonedds': 'the dds backend, used only without ROS (pip extra [dds])',
          'cma': 'pycma has no rosdep key (pip install cma)'}
#: modules imported only by code a node never runs, and why they are no exec_depend
OPTIONAL = {'pf_sim_bridge': {'matplotlib': 'benchmark plots only (pip extra [bench])',
                              'tqdm': 'benchmark progress bars only (pip extra [bench])'},
            'pf_ros': {'matplotlib': 'pf-report figures only (pip extra [report])'}}
TEST_DEPENDS = {'ament_copyright', 'ament_flake8', 'ament_pep257', 'python3-pytest'}
#: Python module -> its PyPI distribution, where the names differ
PYPI = {'yaml': 'pyyaml', 'PIL': 'pillow', 'pybullet_data': 'pybullet'}


def imported(pkg):
    """Top-level modules imported anywhere in a package's code (not its tests)."""
    base = ROOT / pkg
    files = list((base / pkg).rglob('*.py')) + list((base / 'launch').glob('*.py'))
    mods = set()
    for f in files:
        for node in ast.walk(ast.parse(f.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                mods |= {a.name.split('.')[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                mods.add(node.module.split('.')[0])
    if pkg == 'pf_ros':
        mods |= {t.split('/')[0] for t in MESSAGE_TYPES}
    return {m for m in mods if m not in sys.stdlib_module_names and m != pkg}


@pytest.mark.parametrize('pkg', PACKAGES)
def test_exec_depends_are_exactly_the_imports(pkg):
    declared = {d.name for d in parse_package(str(ROOT / pkg)).exec_depends}
    wanted = {ROSDEP.get(m, m) for m in imported(pkg)
              if m not in NO_KEY and m not in OPTIONAL.get(pkg, {})}
    assert declared == wanted, {'missing': sorted(wanted - declared),
                                'not imported': sorted(declared - wanted)}


@pytest.mark.parametrize('pkg', PACKAGES)
def test_ament_lint_tests_license_and_colcon_test_dependency(pkg):
    package = parse_package(str(ROOT / pkg))
    assert {d.name for d in package.test_depends} == TEST_DEPENDS
    for name in ('test_flake8.py', 'test_pep257.py', 'test_copyright.py'):
        assert (ROOT / pkg / 'test' / name).is_file(), name
    assert (ROOT / pkg / 'LICENSE').read_text() == (ROOT / 'LICENSE').read_text()
    assert 'Apache License' in (ROOT / 'LICENSE').read_text()
    assert "'test': ['pytest']" in (ROOT / pkg / 'setup.py').read_text()  # colcon test runs


def setup_requirements(pkg):
    """install_requires and extras_require of a package's setup.py, read without running it."""
    tree = ast.parse((ROOT / pkg / 'setup.py').read_text(encoding='utf-8'))
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', '') == 'setup')
    kw = {k.arg: ast.literal_eval(k.value) for k in call.keywords
          if k.arg in ('install_requires', 'extras_require')}
    return set(kw.get('install_requires', [])), kw.get('extras_require', {})


@pytest.mark.parametrize('pkg', PACKAGES)
def test_pip_requirements_are_exactly_the_imports(pkg):
    """What the code imports is a requirement or an extra (ROS packages come from ROS)."""
    required, extras = setup_requirements(pkg)
    optional = {r.split('=')[0] for name, reqs in extras.items() if name != 'test'
                for r in reqs}
    ros = {d.name for d in parse_package(str(ROOT / pkg)).exec_depends} - set(ROSDEP.values())
    wanted = {PYPI.get(m, m) for m in imported(pkg) - (ros - set(PACKAGES))} | {'setuptools'}
    assert required | optional == wanted, {'missing': sorted(wanted - required - optional),
                                           'not imported': sorted(required - wanted)}
    assert not required & optional, 'a requirement and an extra both'


def test_lint_tests_skip_cleanly_without_ament():
    import subprocess
    proc = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                           'test'], cwd=ROOT / 'pf_msgs_py', capture_output=True, text=True,
                          timeout=120)
    try:
        import ament_flake8  # noqa: F401
    except ImportError:
        # whole modules skipped: pytest's 'no tests collected' (5), which colcon accepts
        assert proc.returncode in (0, 5) and '3 skipped' in proc.stdout, proc.stdout + proc.stderr


def test_launch_file_is_installed():
    setup_py = (ROOT / 'pf_ros' / 'setup.py').read_text()
    assert "glob('launch/*.launch.py')" in setup_py
    assert (ROOT / 'pf_ros' / 'launch' / 'session.launch.py').is_file()


#: ament_pep257's "ament" convention (ament_pep257/main.py): every pydocstyle check but these
AMENT_PEP257_IGNORE = 'D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404'


def pending_files():
    """Return the files .flake8 lists as pending a rewrite (cleaned after it)."""
    import configparser
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / '.flake8')
    lines = cfg['flake8']['per-file-ignores'].split('\n')
    return {line.split(':')[0].strip() for line in lines if ':' in line}


def test_pep257_as_ament_pep257_checks_it():
    """
    ament_pep257's checks (pydocstyle, ament convention) on each package's own files.

    As ament_pep257 calls it: pydocstyle's ``check()`` with no property decorators, so a
    property's docstring must be in the imperative mood too (the command line exempts them).
    """
    pydocstyle = pytest.importorskip('pydocstyle')
    pending = pending_files()
    files = [str(f) for pkg in PACKAGES for f in (ROOT / pkg).rglob('*.py')
             if 'egg-info' not in str(f) and str(f.relative_to(ROOT)) not in pending]
    errors = [f'{e.filename}:{e.line} {e.definition}: {e.message}' if hasattr(e, 'code')
              else str(e) for e in pydocstyle.check(files, ignore=AMENT_PEP257_IGNORE.split(','))]
    assert not errors, '\n'.join(errors)
