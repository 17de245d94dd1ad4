"""swimkit: learned, physically based swimming animation.

Data flow: simulate -> gait -> dataset -> distil -> export -> runtime.
"""
__version__ = "0.1.0"


def limit_blas_threads() -> None:
    """Keep numpy's OpenBLAS to one thread unless the caller chose otherwise. Our numpy arrays are
    small, the C++ simulator batch owns the cores, and OpenBLAS' idle worker threads spin on them
    (seen in profiles of the simulator and of training). Effective only before numpy is imported,
    so the command-line entry points call it first."""
    import os
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
