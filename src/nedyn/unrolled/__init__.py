"""Code generation: the generic kernels unrolled over one robot's bodies, as straight-line programs.

One floor above :mod:`nedyn.kernels` (whose generic recursions it traces) and below
:mod:`nedyn.dynamics` (which runs what it generates):

* :mod:`~nedyn.unrolled.program` -- the straight-line program over scalars (folding, common
  subexpressions, the ``assuming`` blocks);
* :mod:`~nedyn.unrolled.tracing` -- the tracer: the generic kernels' own source run on placeholders;
* :mod:`~nedyn.unrolled.python_source`, :mod:`~nedyn.unrolled.llvm`, :mod:`~nedyn.unrolled.c` --
  the printers and the compiler: a program as Python, as LLVM, as C99;
* :mod:`~nedyn.unrolled.layout`, :mod:`~nedyn.unrolled.blocks` -- a program run on
  ``BLOCK_SAMPLES`` samples at once;
* :mod:`~nedyn.unrolled.template` -- the generated module's text;
* :mod:`~nedyn.unrolled.generated`, :mod:`~nedyn.unrolled.cache_files` -- :func:`nedyn.specialize`,
  the cache key and the trusted cache;
* :mod:`~nedyn.unrolled.codegen`, :mod:`~nedyn.unrolled.c_names` -- :func:`nedyn.codegen`.
"""
