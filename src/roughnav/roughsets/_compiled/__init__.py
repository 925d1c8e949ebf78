"""The compiled (numba) kernels of the engine: partitions and discernibility words, minimal
hitting sets and absorption, rule search, grouping and votes. Private to the engine."""


__all__ = [
]
