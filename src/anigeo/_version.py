"""The package version, in a base module so that the CLI reads it without the facade."""

__version__ = "0.1.0"
