"""swimkit: learned, physically based swimming animation.

Data flow: simulate -> gait -> dataset -> distil -> export -> runtime.
"""
__version__ = "0.1.0"
