"""
pf-report: a session folder becomes an HTML page.

Its every image exists and decodes, and headless Chromium loads it with all its images;
pf-status's screen and its no-answer exit.
"""
import os
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image
import pytest

from pf_msgs_py import Status
from pf_ros.report import main as report_main
from pf_ros.session_store import SessionStore
from pf_ros.status_cli import render

pytest.importorskip('matplotlib')

CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic',
                  '--no-first-run', '--disable-background-networking',
                  '--disable-component-update', '--disable-sync']
CHECK_PAGE = """<!DOCTYPE html><html><body><iframe id="f" src="index.html"></iframe><script>
document.getElementById('f').onload = function () {
  var imgs = Array.prototype.slice.call(this.contentDocument.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  document.body.setAttribute('data-images', imgs.length + ':' + ok.length);
};
</script></body></html>
"""


def make_session(folder):
    store = SessionStore(str(folder))
    store.set_meta('session', 'abc123')
    d = 5
    for pid in range(6):
        store.add_demonstration(pid, [0] * d, list(np.eye(d)[pid % d]), {'wall_time_s': 0.1})
    for q in range(1, 6):
        store.add_answer(q, q, q - 1, ['new', 'best', 'tie', 'new', 'skip'][q - 1],
                         latency_s=0.5 * q)
        store.log_event('score', {'subject': 'recommendation', 'iteration': q,
                                  'normalised': q / 5.0, 'policy_id': q})
        store.log_event('belief', {'n_answers': q, 'w_mean': list(np.linspace(-.5, .5, d)),
                                   'w_spread': [0.1] * d, 'noise_estimate': 0.25 + q / 100})
    store.close()
    frames = [Image.new('RGB', (32, 32), (i * 40, 0, 0)) for i in range(3)]
    os.makedirs(folder / 'render')
    frames[0].save(folder / 'render' / 'policy_4.gif', save_all=True, append_images=frames[1:])


def test_report_page_has_every_figure_and_each_image_decodes(tmp_path, capsys):
    make_session(tmp_path)
    assert report_main([str(tmp_path)]) == 0
    page = tmp_path / 'report' / 'index.html'
    assert f'wrote {page}' in capsys.readouterr().out
    srcs = re.findall(r'<img src="([^"]+)"', page.read_text())
    assert set(srcs) == {'answers.png', 'utility.png', 'weights.png', 'noise.png', 'time.png',
                         'best.gif'}
    for src in srcs:
        with Image.open(tmp_path / 'report' / src) as img:
            img.load()
            assert img.size[0] > 16


def test_a_gridworld_sessions_weights_are_drawn_on_its_grid(tmp_path):
    store = SessionStore(str(tmp_path))
    store.set_meta('parameters', {'task': 'gridworld'})
    mean = np.zeros(25)
    mean[24] = 0.9  # the far corner, bottom right
    store.log_event('belief', {'n_answers': 3, 'w_mean': mean.tolist(), 'w_spread': [0.1] * 25})
    store.close()
    assert report_main([str(tmp_path)]) == 0
    with Image.open(tmp_path / 'report' / 'weights.png') as img:
        width, height = img.size
        pixels = np.asarray(img.convert('RGB')).astype(int)
    assert height > 0.75 * width  # a square grid, not the bar chart (6 x 3)
    # the valued corner (brown) is drawn bottom right of the grid, left of the colour bar
    rows, cols = np.nonzero(pixels[:, :int(0.72 * width), 0] - pixels[:, :int(0.72 * width), 2]
                            > 80)
    assert len(rows) > 500 and rows.mean() > 0.7 * height and cols.mean() > 0.5 * width
    make_session(tmp_path / 'bars')  # another task: a bar per feature
    assert report_main([str(tmp_path / 'bars')]) == 0
    with Image.open(tmp_path / 'bars' / 'report' / 'weights.png') as img:
        assert img.size[1] < 0.6 * img.size[0]


def test_report_of_a_folder_without_a_session_says_so(tmp_path, capsys):
    assert report_main([str(tmp_path / 'nothing')]) == 2
    assert 'no session database' in capsys.readouterr().err


def _database(folder, statement):
    folder.mkdir()
    db = sqlite3.connect(str(folder / SessionStore.FILE))
    db.execute(statement)
    db.commit()
    db.close()
    return folder


def test_a_report_folder_that_cannot_be_written_is_said_not_a_traceback(tmp_path, capsys):
    make_session(tmp_path)
    (tmp_path / 'report').write_text('a file where the report folder goes')
    assert report_main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'pf-report: cannot write the report in {tmp_path}')


def test_the_report_never_writes_the_session_store(tmp_path, capsys):
    make_session(tmp_path)
    store = tmp_path / SessionStore.FILE
    before = store.read_bytes()
    assert report_main([str(tmp_path)]) == 0
    assert store.read_bytes() == before
    other = _database(tmp_path / 'other', 'CREATE TABLE photos (name TEXT)')
    assert report_main([str(other)]) == 2
    assert 'not a session' in capsys.readouterr().err
    assert sqlite3.connect(str(other / SessionStore.FILE)).execute(
        'SELECT name FROM sqlite_master').fetchall() == [('photos',)]
    cut = _database(tmp_path / 'cut',  # a store with its meta table and nothing else
                    'CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)')
    assert report_main([str(cut)]) == 2
    assert 'cannot be read as a session (no such table' in capsys.readouterr().err


def test_headless_chromium_loads_the_report_with_all_its_images(tmp_path):
    browser = shutil.which('chromium') or shutil.which('chromium-browser')
    if browser is None:
        pytest.skip("no chromium (scripts/test.sh installs Debian's chromium where it can)")
    make_session(tmp_path)
    assert report_main([str(tmp_path)]) == 0
    check = tmp_path / 'report' / 'check.html'
    check.write_text(CHECK_PAGE)
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.run([browser] + CHROMIUM_FLAGS + [
            f'--user-data-dir={profile}', '--allow-file-access-from-files',
            '--virtual-time-budget=10000', '--dump-dom', check.as_uri()],
            capture_output=True, text=True, timeout=120)
    m = re.search(r'data-images="(\d+):(\d+)"', proc.stdout)
    assert m, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert m.group(1) == m.group(2) == '6'


def test_pf_status_screen_shows_the_graph():
    st = Status(node='learner', state='waiting_answer', n_queries=4, n_answers=3,
                open_query_id=4, best_policy_id=7, task='gridworld', w_mean=[0.1, 0.8, -0.2],
                w_spread=[0.2, 0.05, 0.3], noise_estimate=0.25, session='abc',
                rejected={'preference:stale_query': 1}, rejected_total=1)
    text = render({'learner': st, 'executor': Status(node='executor', state='ready')})
    for part in ('learner', 'executor', 'session:  abc', 'open #4; 4 asked, 3 answered',
                 'policy 7', "learner {'preference:stale_query': 1}",
                 '[1] +0.800 +- 0.050', 'M = 0.250'):
        assert part in text, text


def test_pf_status_says_when_nothing_answers(dds_domain, tmp_path):
    pytest.importorskip('cyclonedds')
    env = dict(os.environ)
    code = 'import sys; from pf_ros.status_cli import main; sys.exit(main())'
    proc = subprocess.run([sys.executable, '-P', '-c', code, '--transport', 'dds',
                           '--timeout', '1'], env=env, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and 'no node answered' in proc.stderr
    proc = subprocess.run([sys.executable, '-P', '-c', code, '--session', str(tmp_path)],
                          env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and 'no session settings' in proc.stderr
