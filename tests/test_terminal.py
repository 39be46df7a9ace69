"""
The person's terminal (pf_ros.terminal) over a fake learner.

Keys become preferences, an answer is shown as taken only when the learner's status shows
it, refusals re-ask, undo retracts the last answer and the re-opened query is asked again,
quitting waits.
"""
import time

from pf_msgs_py import Candidate, Demonstration, Preference, Query, Score, Status
from pf_ros.feedback_core import FeedbackConfig, FeedbackCore
from pf_ros.terminal import pair_gif_path, side_by_side_text, TerminalUI


class FakeLearner:
    """
    Answer in order; 'undo' retracts the last one and re-opens its query.

    The learner-side contract of main's undo.
    """

    def __init__(self):
        self.answers, self.next_id, self.rejected = [], 1, 0
        self.open = None

    def ask(self, new, best):
        self.open = Query(query_id=self.next_id, new_policy_id=new, best_policy_id=best,
                          session='s')
        self.next_id += 1
        return self.open

    def status(self, reason=''):
        return Status(node='learner', state='waiting_answer' if self.open else 'idle',
                      n_answers=len(self.answers), rejected_total=self.rejected,
                      open_query_id=self.open.query_id if self.open else None,
                      last_rejection=reason, session='s', w_mean=[0.1, 0.7],
                      w_spread=[0.2, 0.1], noise_estimate=0.25, best_policy_id=3)

    def take(self, pref: Preference):
        if pref.winner == 'undo':
            q = self.answers.pop()
            self.open = q
            self.next_id = q.query_id + 1
            return self.status()
        if self.open is None or pref.query_id != self.open.query_id:
            self.rejected += 1
            return self.status('preference:stale_query')
        self.answers.append(self.open)
        self.open = None
        return self.status()


def says(out):
    return '\n'.join(v for k, v in out if k == 'say')


def prefs(out):
    return [v for k, v in out if k == 'preference']


def make():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal')))
    learner = FakeLearner()
    ui.on_status(learner.status(), 0.0)
    return ui, learner


def test_a_key_answers_and_is_taken_only_when_the_learner_says_so():
    ui, learner = make()
    out = ui.on_query(learner.ask(2, 1), 1.0)
    assert '== query #1 ==' in says(out) and 'policy 2' in says(out)
    out = ui.on_key('n', 2.0)
    (pref,) = prefs(out)
    assert (pref.query_id, pref.winner) == (1, 'new')
    assert 'sent' in says(out) and 'taken' not in says(out)
    assert ui.pending is not None
    assert 'storing your answer' in ui.status_line(2.1)
    out = ui.on_status(learner.take(pref), 2.5)
    assert 'taken: query #1: NEW is better (1 answers stored)' in says(out)
    assert ui.pending is None
    line = ui.status_line(3.0)
    assert line.startswith('1 answers') and 'state 1 best (w +0.70 +- 0.10)' in line
    ui.on_candidate(Candidate(policy_id=9, task='nao_reach', kind='vector', params=[0.0]), 3.0)
    assert 'belief: feature 1 best' in ui.status_line(3.0)  # a motion's features, not states
    assert 'noise M 0.25' in line


def test_an_answer_from_another_terminal_shows_as_pf_says():
    ui, learner = make()
    ui.on_query(learner.ask(2, 1), 1.0)
    out = ui.on_text('best', 2.0, topic='feedback')
    assert prefs(out)[0].winner == 'best'
    assert 'sent from pf-say (pf/feedback): query #1: BEST stays' in says(out)
    ui.on_status(learner.take(prefs(out)[0]), 2.5)
    out = ui.on_text('undo', 3.0, topic='feedback')
    assert 'sent from pf-say (pf/feedback): undo your answer to query #1' in says(out)


def test_undo_naming_a_query_in_terminal_mode_is_checked_as_in_topic_mode():
    ui, learner = make()
    for new, best in ((2, 1), (3, 2)):
        ui.on_query(learner.ask(new, best), 1.0)
        ui.on_status(learner.take(prefs(ui.on_key('n', 2.0))[0]), 2.5)
    out = ui.on_text('undo #1', 3.0, topic='feedback')
    assert prefs(out) == [] and ui.core.last_rejection.startswith('feedback:not_last_answer')
    assert [(p.query_id, p.winner) for p in prefs(ui.on_text('undo #2', 3.5, 'feedback'))] \
        == [(2, 'undo')]


def test_the_screen_shows_no_terminal_escapes_from_the_network():
    import io
    from pf_ros.terminal_io import Screen
    out = io.StringIO()
    Screen(out).say('from another terminal (pf-say): \x1b[2J\x1b[H\x1b[8mnew\rx')
    assert out.getvalue() == 'from another terminal (pf-say): ?[2J?[H?[8mnew?x\n'


def test_a_refused_answer_is_asked_again():
    ui, learner = make()
    ui.on_query(learner.ask(2, 1), 1.0)
    out = ui.on_key('b', 2.0)
    learner.open = None  # the learner moved on: the answer is stale
    out = ui.on_status(learner.take(prefs(out)[0]), 2.5)
    assert 'NOT taken by the learner: preference:stale_query' in says(out)
    assert '== query #1 ==' in says(out)
    assert prefs(ui.on_key('t', 3.0))[0].winner == 'tie'  # answerable again


def test_undo_retracts_the_last_answer_and_the_reopened_query_is_asked_again():
    ui, learner = make()
    ui.on_query(learner.ask(2, 1), 1.0)
    ui.on_status(learner.take(prefs(ui.on_key('n', 2.0))[0]), 2.1)
    ui.on_query(learner.ask(3, 2), 3.0)
    out = ui.on_key('u', 4.0)
    (pref,) = prefs(out)
    assert (pref.query_id, pref.winner) == (1, 'undo')
    out = ui.on_status(learner.take(pref), 4.1)
    assert 'undone: your answer to query #1 is retracted (0 answers stand)' in says(out)
    out = ui.on_query(learner.open, 4.2)  # the learner re-publishes query 1
    assert '== query #1 ==' in says(out)
    (pref,) = prefs(ui.on_key('b', 5.0))
    assert (pref.query_id, pref.winner) == (1, 'best')
    ui.on_status(learner.take(pref), 5.1)
    assert [q.query_id for q in learner.answers] == [1]
    out = ui.on_query(learner.ask(4, 2), 6.0)  # the next query is asked (ids may repeat)
    assert '== query #2 ==' in says(out)


def test_undo_with_nothing_answered_and_a_refused_undo_keep_the_history():
    ui, learner = make()
    assert 'nothing to undo' in says(ui.on_key('u', 1.0))
    ui.on_query(learner.ask(2, 1), 1.0)
    ui.on_status(learner.take(prefs(ui.on_key('n', 2.0))[0]), 2.1)
    ui.on_key('u', 3.0)
    learner.rejected += 1  # a learner without undo refuses it
    out = ui.on_status(learner.status('preference:invalid_answer'), 3.1)
    assert 'NOT taken' in says(out) and ui.core.history == [1]


def test_quit_waits_for_a_pending_answer():
    ui, learner = make()
    ui.on_query(learner.ask(2, 1), 1.0)
    pref = prefs(ui.on_key('n', 2.0))[0]
    out = ui.on_key('q', 2.1)
    assert not any(k == 'quit' for k, _ in out) and not ui.ready_to_quit()
    assert 'wait' in says(ui.on_key('b', 2.2))  # one answer at a time
    out = ui.on_status(learner.take(pref), 2.5)
    assert any(k == 'quit' for k, _ in out) and ui.ready_to_quit()


def test_words_unknown_keys_progress_and_the_side_by_side_gif():
    ui, learner = make()
    assert 'no question is open' in says(ui.on_key('new', 0.5))
    assert 'unknown key' in says(ui.on_key('x', 0.5))
    ui.on_candidate(Candidate(policy_id=2, task='t'), 1.0)
    assert 'robot is demonstrating policy 2 (4 s)' in ui.status_line(5.0)
    ui.on_demonstration(Demonstration(policy_id=2, task='t', features=[1.0],
                                      frames_path='/r/policy_2.gif'))
    out = ui.on_query(learner.ask(2, 1), 6.0)
    gif = pair_gif_path('/r/policy_2.gif', 2, 1)
    assert gif == '/r/pair_2_1.gif' and ('open', gif) in out and gif in says(out)
    assert ('replay', (2, 1)) in ui.on_key('r', 7.0)
    assert prefs(ui.on_key('skip', 8.0))[0].winner == 'skip'
    ui.on_score(Score(policy_id=3, task='t', true_utility=1.0, subject='recommendation',
                      normalised=0.87))
    assert 'recommendation 0.87 of optimum' in ui.status_line(9.0)


def test_the_robots_exploration_shows_its_progress():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal')))
    ui.on_status(Status(node='learner', state='waiting_world'), 0.0)
    ui.on_status(Status(node='executor', state='collecting', progress=0.42), 0.0)
    assert 'exploring its moves for the learner (executor: collecting 42%)' in \
        ui.status_line(1.0)


def test_a_world_the_learner_refuses_is_said_not_waited_on():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal')))
    ui.on_status(Status(node='learner', state='waiting_world', rejected_total=1,
                        last_rejection='transitions:session_does_not_fit: features of '
                        'dimension 1, expected 25'), 0.0)
    line = ui.status_line(1.0)
    assert 'the learner refuses the world described: transitions:session_does_not_fit' in line
    assert 'exploring' not in line


def test_a_resumed_continuous_session_names_features_before_any_candidate():
    from pf_msgs_py import BestPolicy
    ui, learner = make()
    assert 'belief: state 1 best' in ui.status_line(1.0)
    ui.on_best_policy(BestPolicy(iteration=4, task='nao_reach', kind='vector', params=[0.1]))
    assert 'belief: feature 1 best' in ui.status_line(2.0)


def test_after_a_restart_undo_retracts_the_learners_last_stored_answer():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal'), learner='learner'))
    st = Status(node='learner', state='waiting_answer', n_answers=3, open_query_id=4,
                last_answer_id=3, session='abc')
    ui.on_status(st, 0.0)
    ui.core.on_learner_status(st, 0.0)
    out = ui.on_key('u', 1.0)
    assert [(p.query_id, p.winner) for p in prefs(out)] == [(3, 'undo')]
    assert 'sent: undo your answer to query #3' in says(out)


def test_a_resumed_session_is_announced():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal')))
    st = Status(node='learner', state='waiting_answer', n_answers=4, session='abc')
    assert 'resumed session abc: 4 answers already stored' in says(ui.on_status(st, 0.0))


def test_pf_say_undo_goes_to_the_last_answer_of_the_feedback_node():
    core = FeedbackCore(FeedbackConfig(mode='topic'))
    core.on_query(Query(query_id=1, new_policy_id=2, best_policy_id=1), 0.0)
    core.on_text('new', 1.0)
    core.on_query(Query(query_id=2, new_policy_id=3, best_policy_id=2), 2.0)
    assert core.on_text('undo #2', 3.0)[0][0] == 'status'  # not the last answer
    assert core.last_rejection.startswith('feedback:not_last_answer')
    (key, pref), _ = core.on_text('undo', 3.0)
    assert key == 'preference' and (pref.query_id, pref.winner) == (1, 'undo')


def test_a_gif_opens_in_the_viewer_when_there_is_a_display(tmp_path, monkeypatch):
    from pf_ros.terminal_io import open_file
    fake = tmp_path / 'xdg-open'
    fake.write_text(f'#!/bin/sh\necho "$1" > {tmp_path}/opened\n')
    fake.chmod(0o755)
    gif = tmp_path / 'pair_2_1.gif'
    gif.write_bytes(b'GIF89a')
    monkeypatch.setenv('PATH', f'{tmp_path}:/usr/bin:/bin')
    monkeypatch.delenv('PF_NO_VIEWER', raising=False)
    monkeypatch.delenv('DISPLAY', raising=False)
    monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
    assert not open_file(str(gif))  # no display: nothing to open it on, and no error
    monkeypatch.setenv('DISPLAY', ':99')
    assert not open_file(str(tmp_path / 'missing.gif'))
    assert open_file(str(gif))
    for _ in range(100):
        if (tmp_path / 'opened').exists():
            break
        time.sleep(0.05)
    assert (tmp_path / 'opened').read_text().strip() == str(gif)


def test_two_text_maps_show_side_by_side_and_their_shared_legend_once():
    new, best = '[@] .\n .  .\n\nlegend: @ most', '[.] .\n . (@)\n\nlegend: @ most'
    assert side_by_side_text(new, best, ('NEW (policy 2)', 'BEST (policy 1)')).split('\n') == [
        'NEW (policy 2)        BEST (policy 1)',
        '[@] .                 [.] .',
        ' .  .                  . (@)',
        '',
        'legend: @ most']
    # pictures of different heights and no shared legend: every line kept, in place
    assert side_by_side_text('a\nb\nc', 'x\n\ny', ('L', 'R')).split('\n') == [
        'L        R', 'a        x', 'b', 'c        y']
    # too wide for the terminal side by side: one above the other, each under its title
    wide = side_by_side_text('n' * 70, 'b' * 70, ('NEW', 'BEST'), columns=120).split('\n')
    assert wide == ['NEW', 'n' * 70, 'BEST', 'b' * 70]


def test_a_question_shows_the_text_maps_when_demonstrations_are_rendered():
    ui = TerminalUI(FeedbackCore(FeedbackConfig(mode='terminal')), render_dir='/r')
    learner = FakeLearner()
    ui.on_status(learner.status(), 0.0)
    out = ui.on_query(learner.ask(2, 1), 1.0)
    pictures = [v for k, v in out if k == 'picture']
    assert pictures == [('/r/policy_2.txt', '/r/policy_1.txt',
                         ('NEW (policy 2)', 'BEST so far (policy 1)'))]
    assert [k for k, _ in out].index('picture') > [k for k, _ in out].index('say')
    assert ('picture', pictures[0]) in ui.on_key('r', 2.0)  # shown again on replay
    plain, learner = make()  # nothing rendered: no picture to show
    assert not [k for k, _ in plain.on_query(learner.ask(2, 1), 1.0) if k == 'picture']


def test_a_picture_file_is_read_safely_whatever_it_holds(tmp_path):
    from pf_ros.terminal_io import read_picture
    good = tmp_path / 'policy_1.txt'
    good.write_text('[@] .\n .  .\n')
    assert read_picture(str(good)) == '[@] .\n .  .\n'
    assert read_picture(str(tmp_path / 'missing.txt')) is None
    bad = tmp_path / 'bad.txt'
    bad.write_bytes(b'\xff\xfe\x1b[2Jmap\n')  # not UTF-8, a terminal escape
    assert read_picture(str(bad)) == '\ufffd\ufffd?[2Jmap\n'
    big = tmp_path / 'big.txt'
    big.write_text('x' * 100000)
    text = read_picture(str(big), limit=100)
    assert text.startswith('x' * 100) and text.endswith('[cut: the picture is longer]')
    assert len(text) < 200
