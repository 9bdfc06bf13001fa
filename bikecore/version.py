"""bikecore's version, read by the package's metadata and written into its files."""

__version__ = "0.1.0"
