# Copyright 2017 Open Source Robotics Foundation, Inc.
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

import os

import pytest

# As `ros2 pkg create --build-type ament_python` makes it; skipped where ament is not installed.
main_with_errors = pytest.importorskip('ament_flake8.main').main_with_errors

# The repository's .flake8 is ament_flake8's configuration plus the files pending a rewrite.
CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', '.flake8')


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    argv = ['--config', CONFIG] if os.path.isfile(CONFIG) else []
    rc, errors = main_with_errors(argv=argv)
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
