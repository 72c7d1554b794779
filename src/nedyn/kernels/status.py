"""Status codes the kernels return (0 is success); the Python wrappers turn them into exceptions."""

OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, BAD_SHAPE, BAD_RESULT = 0, 1, 2, 3, 4, 5, 6
