"""The player's bad input: a clear error and exit status 2, before any ROS node starts."""
import pytest

from swarm_bringup import player


@pytest.mark.parametrize("option", ["--rate", "--ack-timeout"])
def test_a_rate_or_timeout_that_is_not_positive_is_refused_by_name(option, tmp_path, capsys):
    assert player.main([str(tmp_path), option, "0"]) == 2
    assert f"play: error: {option} must be positive" in capsys.readouterr().err


def test_a_folder_that_is_no_bag_is_refused_with_its_path(tmp_path, capsys):
    missing = tmp_path / "no_such_bag"
    assert player.main([str(missing)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("play: error: ") and str(missing) in err
