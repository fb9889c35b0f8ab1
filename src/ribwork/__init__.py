"""ribwork."""
import os

# LLVM's straight-line (SLP) vectoriser, which numba leaves off, packs independent scalar operations of the element
# kernels into SIMD instructions without reordering any floating-point operation: the same bits, about 5-8 % faster
# (docs/solver-performance.md). numba reads the variable at every compilation, so it holds even when numba was
# imported first; a value set by the user is kept.
os.environ.setdefault("NUMBA_SLP_VECTORIZE", "1")
