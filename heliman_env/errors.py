"""The project's input errors: one base class, `HeliManInputError`, for everything a user can cause by what
they give (a file, an option, an argument, a folder to write), so that the command line turns exactly
these into a one-line message and exit status 2 while a genuine bug keeps its traceback.

Every message names the file or option, the value and what is allowed. The subclasses live where the input
is read (`model.params.ParameterError`, `sim.controls.ControlTableError`, `controllers.ControllerError`);
the ones here are shared by several layers. Standard library only (the bottom of the import graph).

`HeliManInputError` derives from ValueError, so code that caught ValueError before still catches them.
"""

from __future__ import annotations


class HeliManInputError(ValueError):
    """Base of every error caused by the user's input; the message says what to change."""


class OutputError(OSError, HeliManInputError):  # OSError first: its constructor fills errno, strerror, filename
    """An output file or folder cannot be claimed or written (permissions, a full disk, a bad path). Made as
    OSError(errno, message, path): the message is the whole text."""

    def __str__(self) -> str:
        return self.strerror if isinstance(self.strerror, str) else super().__str__()


class OutputExistsError(FileExistsError, OutputError):
    """The output folder exists (and --force was not given), is a file, or another run is writing it."""


class NonFiniteError(HeliManInputError):
    """A run's state or outputs went NaN or infinite: the inputs are outside what the model can integrate.
    Raised after what was recorded up to the last finite sample has been written."""


class ResetNeededError(HeliManInputError):
    """An environment was stepped before its first reset."""
