"""Benchmarks of bikecore against the tools a user would otherwise pick.

Run as ``python -m benchmarks.analysis`` or
``python -m benchmarks.derive`` (the latter from a source checkout);
they print medians and ratios measured in the same run.
"""
