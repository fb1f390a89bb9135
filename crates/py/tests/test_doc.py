"""The package docstring's examples run (the package's entry-point doctest)."""

import doctest

import tether_opt


def test_package_doctest():
    failures, tried = doctest.testmod(tether_opt, verbose=False)
    assert tried >= 3
    assert failures == 0


def test_schema_is_the_cli_schema(cli):
    s = tether_opt.schema()
    assert s == cli.json(["schema"])
    assert "system" in s["properties"]
