"""The package ships the benchmark's published numbers unchanged."""

from __future__ import annotations

from bikecore.data import load_reference


def test_shipped_reference_equals_the_published_copy(reference):
    shipped = load_reference()
    copy = reference
    for section in copy:
        assert shipped[section] == copy[section], section
    extra = set(shipped) - set(copy)
    assert extra <= {"name", "source"}


def test_benchmark_parameters_are_table_1(reference):
    import bikecore

    assert bikecore.benchmark_parameters() == reference["parameters"]
