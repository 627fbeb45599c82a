"""Errors that the user caused and that the command line reports in one line."""


class UserError(Exception):
    """A mistake in the user's input (file, flag, value); reported in one line, exit status 2."""
