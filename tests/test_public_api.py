"""Every name the package exports resolves to the object of its sub-package."""

import importlib

import pytest

import piezobeam


@pytest.mark.parametrize("name", sorted(piezobeam._WHERE))
def test_exported_name_resolves(name):
    module = importlib.import_module(f"piezobeam.{piezobeam._WHERE[name]}")
    assert getattr(piezobeam, name) is getattr(module, name)


def test_unknown_name_raises():
    with pytest.raises(AttributeError):
        _ = piezobeam.no_such_thing
