from click.testing import CliRunner

import sculptor
from sculptor.cli import main


def test_version_comes_from_package_metadata():
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert sculptor.__version__ in result.output
