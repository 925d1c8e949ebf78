"""Every user-file loader survives garbled input with the project's own one-line error."""

import pytest
from hypothesis import HealthCheck, given, settings

from tests.fuzz.targets import CLI, TARGETS, check_cli, check_one

# a warning would be a second line on the command line's stderr: make it an error
pytestmark = pytest.mark.filterwarnings("error")


@pytest.mark.parametrize("name", list(TARGETS))
def test_loader_never_raises_anything_else(name, tmp_path_factory):
    strategy, loader, filename = TARGETS[name]
    folder = tmp_path_factory.mktemp("fuzz")

    @settings(max_examples=150, suppress_health_check=list(HealthCheck))
    @given(strategy())
    def run(data):
        check_one(loader, folder / filename, data)

    run()


@pytest.mark.parametrize("name", list(CLI))
def test_cli_exits_2_with_one_line_and_writes_nothing(name, tmp_path_factory):
    strategy, _, _ = TARGETS[name]
    folder = tmp_path_factory.mktemp("cli")

    @settings(max_examples=40, suppress_health_check=list(HealthCheck))
    @given(strategy())
    def run(data):
        check_cli(name, folder, data)

    run()
