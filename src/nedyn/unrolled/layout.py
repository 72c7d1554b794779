"""Where a program's values live when it runs on ``BLOCK_SAMPLES`` samples at once (structure of arrays).

One scratch array ``x`` of ``rows * BLOCK_SAMPLES`` doubles holds, for every lane (sample of the block),
``x[row * BLOCK_SAMPLES + lane]``: the per-sample inputs (gathered by the block function), the outputs
(scattered from it), one status per lane, the sines and cosines of the joint angles, and every
computed value that one stretch of statements hands to a later one.  The statements are cut, in
program order, into stretches of at most ``SEGMENT`` operations; each stretch runs as one loop over
the lanes (:func:`nedyn.unrolled.llvm.lanes`).  Rows of values whose last use has passed are reused.

The module that calls the code (:mod:`nedyn.unrolled.generated`) and the code generation both
compute this layout from the same Listing, so they agree on every row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nedyn.unrolled.program import Listing, Ref

__all__ = ["BLOCK_SAMPLES", "SEGMENT", "Layout", "layout"]
from nedyn.unrolled.blocks import BLOCK_SAMPLES

SEGMENT = 160       # operations per loop over the lanes: enough to amortise the loads, small enough to vectorise


@dataclass
class Layout:
    """Rows of the scratch array (see the module docstring); ``home[k]``: the row temporary k lives in."""

    rows: int = 0
    input_rows: dict[str, int] = field(default_factory=dict)
    output_rows: dict[str, int] = field(default_factory=dict)
    status_row: int = 0
    trig: list[tuple[int, int, int]] = field(default_factory=list)      # (angle row, sine row, cosine row)
    segments: list[list[int]] = field(default_factory=list)             # statements computed in each stretch
    loads: list[list[int]] = field(default_factory=list)                # temporaries read at a stretch's top
    stores: list[list[tuple[Ref, int]]] = field(default_factory=list)   # (value, row) written at its bottom
    home: dict[int, int] = field(default_factory=dict)

    def take(self, count: int = 1) -> int:
        first = self.rows
        self.rows += count
        return first


def _fixed_rows(listing: Listing, plan: Layout) -> list[int]:
    """Rows of the inputs, outputs, status and trigonometry; returns the computed statements."""
    for name, (size, per_sample) in listing.inputs.items():
        if per_sample:
            plan.input_rows[name] = plan.take(size)
    for name, refs in listing.outputs.items():
        plan.output_rows[name] = plan.take(len(refs))
    plan.status_row = plan.take()
    trig: dict[int, tuple[int, int]] = {}
    computed = []
    for k, (op, args) in enumerate(listing.statements):
        if op == "in":
            if args[0] in plan.input_rows:
                plan.home[k] = plan.input_rows[args[0]] + args[1]
        elif op in ("sin", "cos"):
            angle = args[0]
            if angle not in plan.home:
                raise ValueError(f"{listing.name}: sines and cosines are taken of per-sample inputs only")
            if angle not in trig:
                trig[angle] = (plan.take(), plan.take())
                plan.trig.append((plan.home[angle], *trig[angle]))
            plan.home[k] = trig[angle][0 if op == "sin" else 1]
        else:
            computed.append(k)
    return computed


def _uses(listing: Listing, stretches: list[list[int]], outputs: list[tuple[Ref, int]],
          defined: dict[int, int]) -> list[set[int]]:
    """The temporaries each stretch reads; the last one also computes the status and stores the outputs
    that are not computed (constants, inputs)."""
    uses: list[set[int]] = [set() for _ in stretches]
    for s, stretch in enumerate(stretches):
        for k in stretch:
            uses[s].update(a for a in listing.statements[k][1] if isinstance(a, int))
    final = list(listing.checks) + [x for a, b, _ in listing.assumptions for x in (a, b)] + \
        [ref for ref, _ in outputs if ref not in defined]
    uses[-1].update(x for x in final if isinstance(x, int))
    return uses


def layout(listing: Listing) -> Layout:
    """The rows and stretches of ``listing`` run BLOCK_SAMPLES samples at a time."""
    plan = Layout()
    computed = _fixed_rows(listing, plan)
    resident = set(plan.home)                           # inputs and trigonometry: in rows from the start
    stretches = [computed[i:i + SEGMENT] for i in range(0, len(computed), SEGMENT)] or [[]]
    last = len(stretches) - 1
    defined = {k: s for s, stretch in enumerate(stretches) for k in stretch}
    outputs = [(ref, plan.output_rows[name] + i) for name, refs in listing.outputs.items()
               for i, ref in enumerate(refs)]
    uses = _uses(listing, stretches, outputs, defined)

    def crossing(ref: int, s: int) -> bool:     # read in stretch s from a row
        return ref in resident or defined.get(ref, s) < s

    last_use = {ref: s for s, used in enumerate(uses) for ref in used if crossing(ref, s)}
    output_home: dict[Ref, int] = {}
    for ref, row in outputs:
        output_home.setdefault(ref, row)
    free: list[int] = []
    for s, stretch in enumerate(stretches):
        free.extend(plan.home[r] for r, u in last_use.items() if u == s - 1 and r in defined and r not in output_home)
        for k in stretch:
            if k in output_home:
                plan.home[k] = output_home[k]
            elif k in last_use:
                plan.home[k] = free.pop() if free else plan.take()
    for s, stretch in enumerate(stretches):
        inside = set(stretch)
        plan.segments.append(stretch)
        plan.loads.append(sorted(r for r in uses[s] if crossing(r, s)))
        stores: list[tuple[Ref, int]] = [(k, plan.home[k]) for k in stretch if k in last_use and k not in output_home]
        stores += [(ref, row) for ref, row in outputs
                   if (ref in inside if isinstance(ref, int) and ref in defined else s == last)]
        plan.stores.append(stores)
    return plan
