"""The one error type for input the harness refuses.

The CLI turns a :class:`ValidateError` into one line on stderr and exit status 2;
any other exception is a bug in the harness and keeps its traceback.
"""


class ValidateError(Exception):
    """Bad input: the message says what is wrong and what to do about it."""
