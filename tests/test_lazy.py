"""Package attributes imported on first use: every public name resolves, others fail as usual."""

import importlib

import pytest

PACKAGES = ["railstab", "railstab.linear", "railstab.creep", "railstab.dynamics", "railstab.profiles",
            "railstab.contact", "railstab.analysis", "railstab.analysis.sweep"]


@pytest.mark.parametrize("name", PACKAGES)
def test_every_public_name_resolves(name):
    package = importlib.import_module(name)
    missing = [attr for attr in package.__all__ if not hasattr(package, attr)]
    assert missing == []
    assert set(package.__all__) <= set(dir(package))


def test_the_same_object_as_its_home_module():
    import railstab.creep
    import railstab.linear
    from railstab.creep.names import law_name
    from railstab.linear.stability import critical_speed

    assert railstab.linear.critical_speed is critical_speed and railstab.creep.law_name is law_name


def test_unknown_attribute_is_an_attribute_error():
    import railstab.linear

    with pytest.raises(AttributeError, match="no attribute 'critical_sped'"):
        railstab.linear.critical_sped  # noqa: B018
