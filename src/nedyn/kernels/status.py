"""Status codes the kernels return (0 is success); the Python wrappers turn them into exceptions."""

OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, BAD_SHAPE, BAD_RESULT, SINGULAR = 0, 1, 2, 3, 4, 5, 6, 7
# BAD_RESULT: a result came out non-finite; IEEE arithmetic carries any NaN or infinity of the
# inputs into it, so the wrapper then names the offending input (or reports overflow).
# SINGULAR: the mass matrix is not positive definite.
