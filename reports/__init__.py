"""Running, scoring, storing and reporting: the layer above problems and solvers."""


class HydroverifyWarning(UserWarning):
    """Something the user should know that does not stop the work (a skipped stray
    store file, a corrupt case recomputed, a result written to a fallback place).
    The command line prints each as one ``hydroverify: warning:`` line on stderr."""
