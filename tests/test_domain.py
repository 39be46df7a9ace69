"""Choosing a free ROS_DOMAIN_ID: bound ports and other sessions' claims are avoided."""
import os
import random
import subprocess
import sys

from pf_ros import domain


def test_bound_domains_read_from_the_udp_tables(tmp_path):
    table = tmp_path / 'udp'
    rows = ['  sl  local_address rem_address   st', '   0: 0100007F:1CE8 00000000:0000 07',
            '   1: 0100007F:1D02 00000000:0000 07', '   2: 00000000:0035 00000000:0000 07']
    table.write_text('\n'.join(rows) + '\n')  # 0x1CE8 = 7400 (domain 0), 0x1D02 = 7426 (0)
    assert domain.bound_domains([str(table), str(tmp_path / 'missing')]) == {0}
    rows.append('   3: 0100007F:%04X 00000000:0000 07' % (7400 + 250 * 7 + 12))
    table.write_text('\n'.join(rows) + '\n')
    assert domain.bound_domains([str(table)]) == {0, 7}


def test_two_sessions_never_get_one_domain_and_a_dead_claim_is_void(monkeypatch, tmp_path):
    monkeypatch.setattr(domain, 'bound_domains', set)  # this process's own sockets aside
    folder = str(tmp_path / 'claims')
    me = os.getpid()
    got = {domain.free_domain(me, random.Random(1), folder, candidates=[5, 6]) for _ in '12'}
    assert got == {5, 6}
    try:
        domain.free_domain(me, random.Random(1), folder, candidates=[5, 6])
        raise AssertionError('a third session got a claimed domain')
    except RuntimeError as exc:
        assert 'no free ROS_DOMAIN_ID' in str(exc)
    dead = subprocess.Popen([sys.executable, '-c', 'pass'])
    dead.wait()
    with open(os.path.join(folder, '9.claim'), 'w') as fh:
        fh.write(str(dead.pid))
    assert domain.free_domain(me, random.Random(1), folder, candidates=[9]) == 9


def test_the_chosen_domain_is_in_the_safe_range_and_not_bound(monkeypatch, tmp_path):
    monkeypatch.setattr(domain, 'bound_domains', lambda: set(range(1, 101)))
    d = domain.free_domain(os.getpid(), folder=str(tmp_path))
    assert d == 101
    monkeypatch.setattr(domain, 'CLAIMS', str(tmp_path))
    assert domain.main(['--release', '101']) == 0
    assert not os.path.exists(tmp_path / '101.claim')
